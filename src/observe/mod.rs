//! Observables of SPEC §4.
