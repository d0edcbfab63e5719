"""The package's surface: the error hierarchy, the docstring's worked example, typing."""

import doctest
import os

import ripple
from ripple import _errors


def test_worked_example_runs():
    r = doctest.testmod(ripple, verbose=False)
    assert r.attempted > 10 and r.failed == 0


def test_error_hierarchy():
    e = _errors.from_status(-4, "x.obj:3: bad", line=3, column=-1, byte=-1, frame=-1,
                            vertex=-1)
    assert isinstance(e, ripple.FormatError) and isinstance(e, ValueError)
    assert e.code == -4 and e.line == 3 and e.column is None and str(e) == "x.obj:3: bad"
    assert isinstance(_errors.from_status(-3, "m"), OSError)
    assert isinstance(_errors.from_status(-5, "m"), ripple.FormatError)
    assert type(_errors.from_status(-99, "m")) is ripple.Error
    codes = {c.code for c in (ripple.InvalidArgumentError, ripple.OutOfMemoryError,
                              ripple.FileError, ripple.FormatError, ripple.TruncatedError,
                              ripple.LimitError, ripple.MismatchError, ripple.NonFiniteError,
                              ripple.RangeError, ripple.ExistsError, ripple.UnsupportedError,
                              ripple.EmptyError)}
    assert codes == set(range(-12, 0))


def test_typed_package():
    here = os.path.dirname(ripple.__file__)
    assert os.path.exists(os.path.join(here, "py.typed"))
    assert os.path.exists(os.path.join(here, "_core.pyi"))
    assert ripple.version() == ripple.__version__
