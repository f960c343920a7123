//! Safe binding to Ipopt's C interface.
