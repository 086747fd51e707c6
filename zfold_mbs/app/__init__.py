"""The application layer: the ``zfold`` command line, its subcommands, staged cached runs, ``zfold reproduce``.

``cli``        the dispatcher (exit codes: 2 input error, 3 internal failure)
``commands``   one module per subcommand
``pipeline``   staged, cached, interruptible study runs
``reproduce``  the paper's studies end to end from the baseline card
"""
