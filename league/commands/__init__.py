"""One module per ``touchline`` subcommand (see league.cli.COMMANDS)."""
