"""One module per CLI command. Each defines register(subparsers), which adds its parser and
sets `run`; the CLI discovers every module here, so a new command is a new file."""
