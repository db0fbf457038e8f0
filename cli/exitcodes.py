"""Exit status of the command line: 0 ok, 1 changed (``diff``), 2 bad input, 3 computation failed, 130 SIGINT,
141 stdout's pipe closed, 143 SIGTERM."""

from enum import IntEnum


class Exit(IntEnum):
    OK = 0
    CHANGED = 1  # armrank diff: the reports differ
    BAD_INPUT = 2
    COMPUTATION = 3
    PIPE_CLOSED = 141  # 128 + SIGPIPE: the reader of stdout went away (`| head`); nothing is said
    INTERRUPTED = 130
    TERMINATED = 143  # 128 + SIGTERM: stopped as SIGINT stops (a sweep keeps what is done)
