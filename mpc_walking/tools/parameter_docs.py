"""
The README's parameter tables, rendered from the declared parameters.

Usage: ``python -m mpc_walking.tools.parameter_docs``: prints the walk_planner and leg_ik
tables in the README's format; a test checks that the README holds exactly these.
``python -m mpc_walking.tools.parameter_docs README.md`` rewrites them in place.
"""

from __future__ import annotations

from pathlib import Path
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


def rewrite(text: str) -> str:
    """
    Return a README text with each node's table replaced by the declared one.

    :param text: the README, with a ``#### <node>`` heading before each table.
    :return: the new text.
    """
    for node, specs in TABLES.items():
        heading = f'#### {node}\n\n'
        start = text.index(heading) + len(heading)
        end = start
        while text.startswith('|', end):
            end = text.index('\n', end) + 1
        text = text[:start] + table(specs) + text[end:]
    return text


def main(argv: list[str] | None = None) -> int:
    """
    Print both tables under their README headings, or rewrite them in a README.

    :param argv: ``[README]`` to rewrite that file in place.
    :return: exit code.
    """
    args = sys.argv[1:] if argv is None else argv
    if args:
        path = Path(args[0])
        path.write_text(rewrite(path.read_text()))
        return 0
    for node, specs in TABLES.items():
        print(f'#### {node}\n\n{table(specs)}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
