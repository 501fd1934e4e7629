//! Root package: owns the workspace integration tests in `tests/`.
