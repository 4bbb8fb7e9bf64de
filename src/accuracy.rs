//! `skin-sample accuracy`: GPU against the CPU reference (issue 4). Placeholder until that work lands.

/// Runs the subcommand with its own arguments; Err is one line for stderr.
pub fn main(_args: Vec<String>) -> Result<(), String> {
    Err("accuracy: not implemented yet".to_string())
}
