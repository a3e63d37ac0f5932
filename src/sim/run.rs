//! The run loop (placeholder, filled in next).
