"""
The README's parameter tables, rendered from the declared parameters.

Usage: ``python -m mpc_walking.tools.parameter_docs``: prints the walk_planner and leg_ik
tables in the README's format; a test checks that the README holds exactly these.
"""

from __future__ import annotations

import sys

from mpc_walking.ros.parameters import LEG_IK_PARAMETERS, ParameterSpec, WALK_PLANNER_PARAMETERS

HEADER = ('| parameter | default | range | run time | meaning [unit] |\n'
          '|---|---|---|---|---|\n')
TABLES = {'walk_planner': WALK_PLANNER_PARAMETERS, 'leg_ik': LEG_IK_PARAMETERS}


def _default(spec: ParameterSpec) -> str:
    if isinstance(spec.default, list):
        return f'the {len(spec.default)} joints'
    return f'`{spec.default!r}`'


def _range(spec: ParameterSpec) -> str:
    if spec.minimum is None or spec.maximum is None:
        return ''
    return f'[{spec.minimum:g}, {spec.maximum:g}]'


def row(spec: ParameterSpec) -> str:
    """
    Return one parameter's table row.

    :param spec: the declared parameter.
    :return: the Markdown row (no newline).
    """
    run_time = 'read-only' if spec.read_only else 'changeable'
    return (f'| `{spec.name}` | {_default(spec)} | {_range(spec)} | {run_time} | '
            f'{spec.description} |')


def table(specs: tuple[ParameterSpec, ...]) -> str:
    """
    Return a node's whole table.

    :param specs: its parameters.
    :return: header and rows, newline-terminated.
    """
    return HEADER + ''.join(row(spec) + '\n' for spec in specs)


def main() -> int:
    """Print both tables under their README headings."""
    for node, specs in TABLES.items():
        print(f'#### {node}\n\n{table(specs)}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
