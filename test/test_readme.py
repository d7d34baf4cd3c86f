"""The README's parameter tables are the declared parameters, row for row."""

from pathlib import Path

from mpc_walking.tools.parameter_docs import table, TABLES

README = Path(__file__).resolve().parents[1] / 'README.md'


def test_parameter_tables_match_the_declared_parameters():
    text = README.read_text()
    for node, specs in TABLES.items():
        heading = f'#### {node}\n\n'
        assert heading in text, node
        start = text.index(heading) + len(heading)
        assert text[start:].startswith(table(specs)), f'{node}: run python -m ' \
            'mpc_walking.tools.parameter_docs and paste its table into the README'


def test_readme_speaks_of_the_repository_alone():
    assert '../shared' not in README.read_text()
