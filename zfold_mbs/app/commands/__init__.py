"""CLI subcommands, one module each.

Every module here defines ``NAME`` (the subcommand), ``HELP`` (one line),
``add_arguments(parser)`` and ``run(args) -> int``. `zfold_mbs.app.cli`
discovers them, so adding a command never edits a shared file.
"""
