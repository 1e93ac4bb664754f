//! # step-db
pub mod contact;
