//! The `terrasim` command: the library's command line (`terrasim::cli`),
//! one module per subcommand in `src/cli/`.

fn main() -> anyhow::Result<()> {
    terrasim::cli::main()
}
