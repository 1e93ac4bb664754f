//! # step-db
pub mod contact;
pub mod footprint;
pub mod manifest;
pub mod mirror;
pub mod steps;
