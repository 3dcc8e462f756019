"""The library's exception for a parameter outside its allowed range.

:class:`ParameterError` is what the constructors and the keyword checks of :mod:`idmp.validation`
raise for a hyper-parameter, a gain or a choice the mathematics cannot use (``n_kernels=0``,
``overlap=1.5``, ``Lambda <= kappa``).  It subclasses :class:`ValueError`, so callers that catch
``ValueError`` keep working; an application can catch it alone to tell a user's bad setting from a
bug (the pipeline prints it and exits with status 2).  Bad *data* (a NaN sample, times not
increasing, mismatched shapes) stays a plain :class:`ValueError`.
"""

from __future__ import annotations


class ParameterError(ValueError):
    """A parameter of the library outside its allowed range; the message names it and its value."""
