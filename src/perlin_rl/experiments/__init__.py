"""The experiment harness: configs, single training runs, resumable sweeps and their reports.

`perlin-rl train / sweep / report / demo` are thin commands over the modules of this package.
"""
