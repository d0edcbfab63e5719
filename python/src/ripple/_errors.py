"""The exceptions of ripple: one class per status code of the C library.

Every error the library reports is a :class:`ripple.Error` carrying the C status ``code``
(a negative ``RPL_ERR_*`` value, pinned forever), the ``message`` (which names the file and
the place) and the place itself: ``line``, ``column`` (text files, scripts), ``byte``
(binary files, streams), ``frame`` and ``vertex``, each ``None`` when it does not apply.
The subclasses also derive from the matching built-in exception where one fits, so
``except ValueError`` or ``except OSError`` catch them too.
"""

from __future__ import annotations

from typing import Optional


class Error(Exception):
    """Base class of every error ripple's C library reports."""

    code: int = 0
    """The C status code (``RPL_ERR_*``, negative)."""

    def __init__(self, message: str, *, code: Optional[int] = None, line: Optional[int] = None,
                 column: Optional[int] = None, byte: Optional[int] = None,
                 frame: Optional[int] = None, vertex: Optional[int] = None) -> None:
        super().__init__(message)
        if code is not None:
            self.code = code
        self.message = message
        self.line = line
        self.column = column
        self.byte = byte
        self.frame = frame
        self.vertex = vertex

    def __str__(self) -> str:
        return self.message


class InvalidArgumentError(Error, ValueError):
    """RPL_ERR_INVALID_ARG: a bad argument or option."""
    code = -1


class OutOfMemoryError(Error, MemoryError):
    """RPL_ERR_NOMEM: an allocation failed."""
    code = -2


class FileError(Error, OSError):
    """RPL_ERR_IO: a file could not be opened, read, written or renamed."""
    code = -3


class FormatError(Error, ValueError):
    """RPL_ERR_FORMAT: malformed input (syntax, magic, header field, script)."""
    code = -4


class TruncatedError(FormatError):
    """RPL_ERR_TRUNCATED: the input ends before the data its header announces."""
    code = -5


class LimitError(Error, ValueError):
    """RPL_ERR_LIMIT: a count exceeds a configured limit."""
    code = -6


class MismatchError(Error, ValueError):
    """RPL_ERR_MISMATCH: inputs disagree (vertex counts, frame counts, connectivity)."""
    code = -7


class NonFiniteError(Error, ValueError):
    """RPL_ERR_NONFINITE: a coordinate is NaN or infinite."""
    code = -8


class RangeError(Error, ValueError):
    """RPL_ERR_RANGE: an index out of range, or a rate target the input cannot reach."""
    code = -9


class ExistsError(Error, FileExistsError):
    """RPL_ERR_EXISTS: the output exists and overwriting was not allowed."""
    code = -10


class UnsupportedError(Error):
    """RPL_ERR_UNSUPPORTED: valid input that uses something ripple does not support."""
    code = -11


class EmptyError(Error, ValueError):
    """RPL_ERR_EMPTY: an empty file, or a folder / pattern with no frames."""
    code = -12


_BY_CODE = {cls.code: cls for cls in (
    InvalidArgumentError, OutOfMemoryError, FileError, FormatError, TruncatedError,
    LimitError, MismatchError, NonFiniteError, RangeError, ExistsError, UnsupportedError,
    EmptyError)}


def from_status(code: int, message: str, line: int = -1, column: int = -1, byte: int = -1,
                frame: int = -1, vertex: int = -1) -> Error:
    """The exception for a C status and an ``rpl_diag`` (places of -1 become ``None``)."""
    def place(v: int) -> Optional[int]:
        return None if v < 0 else v
    cls = _BY_CODE.get(code, Error)
    return cls(message, code=code, line=place(line), column=place(column), byte=place(byte),
               frame=place(frame), vertex=place(vertex))
