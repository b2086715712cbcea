//! One module per command: each checks its flags, calls the libraries and prints, its
//! output on the writer it is given.

pub mod axis;
pub mod bench;
pub mod dynamics;
pub mod paper;
pub mod run;
pub mod sweep;
pub mod verify;
