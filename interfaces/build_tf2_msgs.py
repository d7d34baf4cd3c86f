"""
Generate and build the ``tf2_msgs`` Python message package into this venv.

Usage: ``python interfaces/build_tf2_msgs.py`` (the Makefile runs it when ``tf2_msgs`` does not
import).

A Jazzy install has ``tf2_msgs``; PyPI has no wheel of it. Its one message the package uses,
``tf2_msgs/msg/TFMessage``, is generated here from its definition (``tf2_msgs/msg/``) with the
PyPI rosidl generators (C structs, the C, introspection and Fast CDR type supports, the Python
bindings), compiled with the system compiler, and installed where the ROS wheels keep theirs
(``<prefix>/lib`` is on the wheels' library path, the package in ``site-packages``). The
``/tf`` topic then carries real ``tf2_msgs/msg/TFMessage`` messages, with the type hash a Jazzy
``tf2_msgs`` has, so the TF publisher is tested for real here.
"""

from __future__ import annotations

import os
from pathlib import Path
import shutil
import subprocess
import sys
import sysconfig
import tempfile

import numpy

PACKAGE = 'tf2_msgs'
HERE = Path(__file__).resolve().parent
PREFIX = Path(sys.prefix)
SITE_PACKAGES = Path(sysconfig.get_paths()['purelib'])
C_ROOTS = ('c', 'typesupport_c', 'introspection_c', 'fastrtps_c')
"""One output root per C generator: two of them name their source the same."""


def _generate(work: Path) -> None:
    # The generators find their templates and dependencies through the ament index.
    os.environ['AMENT_PREFIX_PATH'] = os.pathsep.join(
        filter(None, [str(PREFIX), os.environ.get('AMENT_PREFIX_PATH', '')]))
    from rosidl_adapter.cli import TranslateMsgToIDL
    from rosidl_generator_c.cli import GenerateC
    from rosidl_generator_py.cli import GeneratePython
    from rosidl_typesupport_c.cli import GenerateCTypesupport
    from rosidl_typesupport_fastrtps_c.cli import GenerateFastRTPSCTypesupport
    from rosidl_typesupport_introspection_c.cli import GenerateIntrospectionCTypesupport
    generators = dict(zip(C_ROOTS, (GenerateC, GenerateCTypesupport,
                                    GenerateIntrospectionCTypesupport,
                                    GenerateFastRTPSCTypesupport)))
    idl_root = work / 'idl'
    TranslateMsgToIDL('msg2idl').translate(
        PACKAGE, [f'{HERE / PACKAGE}:msg/TFMessage.msg'], [], idl_root)
    interface = [f'{idl_root}:msg/TFMessage.idl']
    include = [str(PREFIX / 'share')]
    # One root each: two generators name their source detail/tf_message__type_support.c.
    for name, generator in generators.items():
        generator(name).generate(PACKAGE, interface, include, work / name / PACKAGE)
    GeneratePython('py').generate(PACKAGE, interface, include, work / 'py' / PACKAGE)


def _compile(sources: list[Path], output: Path, libraries: list[str], work: Path) -> None:
    includes = [work / name for name in C_ROOTS]
    includes += [PREFIX / 'include'] + sorted((PREFIX / 'include').iterdir())
    includes += [Path(sysconfig.get_paths()['include']), Path(numpy.get_include())]
    cpp = any(source.suffix == '.cpp' for source in sources)
    command = ['g++', '-std=c++17'] if cpp else ['gcc']
    command += ['-shared', '-fPIC', '-O2', '-o', str(output)]
    command += [str(source) for source in sources]
    command += [f'-I{path}' for path in includes]
    command += [f'-L{PREFIX / "lib"}', f'-L{output.parent}', '-Wl,-rpath,$ORIGIN']
    command += [f'-l{library}' for library in libraries]
    subprocess.run(command, check=True)


def _build(work: Path, lib: Path, python_package: Path) -> None:
    def sources(name: str, pattern: str) -> list[Path]:
        return sorted((work / name / PACKAGE / 'msg').rglob(pattern))

    dependencies = ('geometry_msgs', 'std_msgs', 'builtin_interfaces')
    runtime = ['rosidl_runtime_c', 'rcutils']
    generator_c = f'{PACKAGE}__rosidl_generator_c'
    _compile(sources('c', '*.c'), lib / f'lib{generator_c}.so',
             [f'{d}__rosidl_generator_c' for d in dependencies] + runtime, work)
    for kind, pattern in (('introspection_c', '*.c'), ('fastrtps_c', '*.cpp')):
        typesupport = f'rosidl_typesupport_{kind}'
        libraries = [generator_c] + [f'{d}__{typesupport}' for d in dependencies]
        libraries += [typesupport] + runtime
        if kind == 'fastrtps_c':
            libraries += ['rosidl_typesupport_fastrtps_cpp', 'fastcdr']
        _compile(sources(kind, pattern), lib / f'lib{PACKAGE}__{typesupport}.so',
                 libraries, work)
    typesupport_c = f'{PACKAGE}__rosidl_typesupport_c'
    _compile(sources('typesupport_c', '*.cpp'), lib / f'lib{typesupport_c}.so',
             [generator_c, 'rosidl_typesupport_c', 'rcpputils'] + runtime, work)
    py = work / 'py' / PACKAGE
    generator_py = f'{PACKAGE}__rosidl_generator_py'
    python = f'python{sys.version_info.major}.{sys.version_info.minor}'
    _compile(sorted((py / 'msg').glob('*_s.c')), lib / f'lib{generator_py}.so',
             [generator_c] + [f'{d}__rosidl_generator_py' for d in dependencies]
             + [f'{d}__rosidl_generator_c' for d in dependencies] + runtime + [python], work)
    python_package.mkdir(parents=True, exist_ok=True)
    (python_package / 'msg').mkdir(exist_ok=True)
    for kind in ('c', 'fastrtps_c', 'introspection_c'):
        typesupport = f'rosidl_typesupport_{kind}'
        _compile([py / f'_{PACKAGE}_s.ep.{typesupport}.c'],
                 python_package / f'{PACKAGE}_s__{typesupport}.so',
                 [generator_py, f'{PACKAGE}__{typesupport}', generator_c, 'rmw']
                 + runtime + [python], work)
    for module in sorted((py / 'msg').glob('*.py')):
        shutil.copy(module, python_package / 'msg' / module.name)
    (python_package / '__init__.py').write_text('')


def _install_share(work: Path) -> None:
    share = PREFIX / 'share' / PACKAGE / 'msg'
    share.mkdir(parents=True, exist_ok=True)
    shutil.copy(HERE / PACKAGE / 'msg' / 'TFMessage.msg', share)
    shutil.copy(work / 'idl' / 'msg' / 'TFMessage.idl', share)
    index = PREFIX / 'share' / 'ament_index' / 'resource_index' / 'packages'
    index.mkdir(parents=True, exist_ok=True)
    (index / PACKAGE).write_text('')


def main() -> int:
    """Generate, build and install ``tf2_msgs``; return the exit status."""
    with tempfile.TemporaryDirectory() as scratch:
        work = Path(scratch)
        _generate(work)
        _build(work, PREFIX / 'lib', SITE_PACKAGES / PACKAGE)
        _install_share(work)
    print(f'{PACKAGE} built into {PREFIX}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
