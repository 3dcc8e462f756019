"""The stages, one module each; none imports another (they talk through :mod:`pipeline.contracts`).

The order they run in, and what each needs, is :mod:`pipeline.registry`.
"""
