"""How ``squeal`` reads its command line where argparse alone would not do: a negative
value with a unit (``--radius -25m``) is a value, and an argument no subcommand knows is
refused in one line naming the subcommand (and the closest option)."""
from __future__ import annotations

import argparse
import re

from squeal_ros.params.names import closest_name

#: a value, not an option: a minus sign before a digit (``-25m``, ``-1e-3``, ``-.5``) or
#: ``-inf``; argparse alone takes only plain negative numbers (``-25``, ``-.5``) as values
NEGATIVE_VALUE = re.compile(r'^-(\.?\d|inf$)')


def join_negative_values(argv: list[str]) -> list[str]:
    """``argv`` with ``--option -25m`` written as ``--option=-25m``.

    argparse takes a word that starts with '-' for an option unless it is a plain negative
    number, so ``--radius -25m`` would end in "expected one argument"; joined, the value
    reaches the command's own check ("must be > 0").  No option of squeal looks like a
    negative value, and none of its flags is followed by a value.
    """
    out: list[str] = []
    for word in argv:
        if out and NEGATIVE_VALUE.match(word) and out[-1].startswith('--') \
                and '=' not in out[-1]:
            out[-1] = f'{out[-1]}={word}'
        else:
            out.append(word)
    return out


def _options(parser: argparse.ArgumentParser) -> list[str]:
    return [s for action in parser._actions for s in action.option_strings]


def unknown_reason(command: str, subparsers: dict[str, argparse.ArgumentParser],
                   extra: list[str]) -> str:
    """One line for the arguments ``extra`` that ``squeal COMMAND`` does not take.

    Names the first unknown option (``--metod``: did you mean ``--method``?, or which
    other subcommands have it), or the first unexpected value, and points at
    ``squeal COMMAND --help``.
    """
    options = [a for a in extra if a.startswith('-') and len(a) > 1
               and not NEGATIVE_VALUE.match(a)]
    see = f'see squeal {command} --help'
    if not options:
        return f'{command}: unexpected argument {extra[0]!r}; {see}'
    option = options[0].split('=', 1)[0]
    text = f'{command}: unknown option {option}'
    near = closest_name(option, [s for s in _options(subparsers[command])
                                 if s.startswith('--') == option.startswith('--')])
    if near:
        return f'{text}; did you mean {near}? ({see})'
    others = [name for name, p in subparsers.items() if name != command
              and option in _options(p)]
    where = f' (an option of {", ".join(dict.fromkeys(others))})' if others else ''
    return f'{text}{where}; {see}'
