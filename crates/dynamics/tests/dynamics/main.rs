//! Integration tests of oaca-dynamics, in one test binary.

mod common;
mod consistency;
mod energy;
mod jacobian;
mod loading;
mod no_alloc;
mod params;
mod pinocchio;
mod robot;
mod two_link;
mod urdf_errors;

#[global_allocator]
static ALLOCATOR: oaca_testkit::Counting = oaca_testkit::Counting;
