//! The calibration's checks: one binary, a module per check.

mod checks;
