//! # step-db
pub mod contact;
pub mod mirror;
