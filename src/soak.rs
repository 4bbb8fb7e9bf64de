//! `skin-sample soak`: long runs (issue 8). Placeholder until that work lands.

/// Runs the subcommand with its own arguments; Err is one line for stderr.
pub fn main(_args: Vec<String>) -> Result<(), String> {
    Err("soak: not implemented yet".to_string())
}
