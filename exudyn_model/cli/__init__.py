"""The command-line programs: one `powertrain` command with a subcommand per program (cli.main, its table
SUBCOMMANDS), also installed as powertrain-run, powertrain-validate, powertrain-engine, powertrain-modal,
powertrain-excitations; cases/*.py run the same mains from a checkout)."""
