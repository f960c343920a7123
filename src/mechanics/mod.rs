//! mechanics layer.
