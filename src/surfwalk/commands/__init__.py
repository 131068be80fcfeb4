"""Subcommands of the `surfwalk` CLI, one module each: ``register(subparsers)`` and ``run(args)``."""
