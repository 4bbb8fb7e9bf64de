//! `skin-sample bench`: run time against error (issue 5). Placeholder until that work lands.

/// Runs the subcommand with its own arguments; Err is one line for stderr.
pub fn main(_args: Vec<String>) -> Result<(), String> {
    Err("bench: not implemented yet".to_string())
}
