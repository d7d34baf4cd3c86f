"""
Report what a params file or a ``-p`` gave the node that it does not use.

rclpy silently ignores overrides of parameters that are never declared, and a params file
whose node key does not match the node: a typo (``max_foward``) or a wrong key would leave
the robot on defaults without a word. At start-up each is named in a warning.
"""

from __future__ import annotations

import difflib
import fnmatch
from pathlib import Path
from typing import Iterable, Sequence

from rclpy.node import Node
import yaml


def params_files(argv: Sequence[str]) -> list[Path]:
    """
    Return the ``--params-file`` arguments of a command line.

    :param argv: the arguments (ROS arguments included).
    :return: the files, in order.
    """
    return [Path(argv[i + 1]) for i, arg in enumerate(argv[:-1]) if arg == '--params-file']


def _applies(key: str, node_name: str) -> bool:
    """Return True when a params-file node key selects the node (``/ns/name``)."""
    pattern = key if key.startswith('/') else '/' + key
    # rcl's wildcards: ``*`` one token, ``**`` any number of them.
    return (fnmatch.fnmatchcase(node_name, pattern.replace('/**', '*'))
            or pattern == node_name)


def sections_for_other_nodes(files: Iterable[Path], node_name: str) -> list[str]:
    """
    Return a warning for each params file with no section for the node.

    :param files: the params files.
    :param node_name: the node's fully qualified name.
    :return: the warnings.
    """
    warnings = []
    short = node_name.rsplit('/', 1)[-1]
    for path in files:
        try:
            content = yaml.safe_load(path.read_text())
        except (OSError, yaml.YAMLError):
            continue   # rcl has already refused a file it cannot read
        keys = [str(k) for k in content] if isinstance(content, dict) else []
        if not any(_applies(key, node_name) for key in keys):
            close = difflib.get_close_matches(short, [k.strip('/').rsplit('/', 1)[-1]
                                                      for k in keys], n=1)
            hint = f' ("{close[0]}" for "{short}"?)' if close else ''
            warnings.append(f'params file {path} has no section for {node_name} (its '
                            f'sections: {", ".join(keys) or "none"}){hint}: none of it '
                            'applies')
    return warnings


def unknown_overrides(node: Node) -> list[str]:
    """
    Return a warning for each override of a parameter the node never declared.

    :param node: the node, after declaring its parameters.
    :return: the warnings, with the closest declared name when there is one.
    """
    declared = list(node.list_parameters([], 0).names)
    warnings = []
    for name in sorted(node._parameter_overrides):
        if node.has_parameter(name):
            continue
        close = difflib.get_close_matches(name, declared, n=1)
        hint = f' (did you mean "{close[0]}"?)' if close else ''
        warnings.append(f'parameter "{name}" is not a parameter of {node.get_name()} and is '
                        f'ignored{hint}')
    return warnings


def report(node: Node, argv: Sequence[str]) -> list[str]:
    """
    Log a warning for every ignored override and params file, and return them.

    :param node: the node, after declaring its parameters.
    :param argv: the command line.
    :return: the warnings.
    """
    warnings = (unknown_overrides(node)
                + sections_for_other_nodes(params_files(argv), node.get_fully_qualified_name()))
    for warning in warnings:
        node.get_logger().warning(warning)
    return warnings
