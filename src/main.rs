//! The `terrasim` command: parses the command line and hands each
//! subcommand to its module in `src/cli/`.

mod cli;

fn main() -> anyhow::Result<()> {
    cli::main()
}
