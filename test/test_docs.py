"""The figure tables in docs/ say which command prints them."""

from pathlib import Path
import re

DOCS = Path(__file__).resolve().parents[1] / 'docs'
# A command that prints figures: a module of the package, a make target or a repository script.
COMMAND = re.compile(
    r'python -m mpc_walking\.|`make [a-z-]+|python bags/|mpc_walking\.(sim|tools)\.')
NUMBER = re.compile(r'\d+\.\d+|\d+ (of|/) \d+|\d+ ?%')


def _figure_tables(text):
    """Yield (first line number, section text) of every table holding measured figures."""
    lines = text.split('\n')
    headings = [i for i, line in enumerate(lines) if line.startswith('#')] + [len(lines)]
    i, fenced, start = 0, False, None
    while i < len(lines):
        line = lines[i]
        if line.startswith('```'):
            if not fenced:
                fenced, start = True, i
            else:
                fenced = False
                block = '\n'.join(lines[start + 1:i])
                if not lines[start].startswith('```sh') and NUMBER.search(block):
                    yield start, _section(lines, headings, start)
        elif not fenced and line.startswith('|') and (i == 0 or not lines[i - 1].startswith('|')):
            end = i
            while end < len(lines) and lines[end].startswith('|'):
                end += 1
            if NUMBER.search('\n'.join(lines[i + 2:end])):
                yield i, _section(lines, headings, i)
        i += 1


def _section(lines, headings, index):
    before = max(h for h in headings if h <= index) if any(h <= index for h in headings) else 0
    after = min(h for h in headings if h > index)
    return '\n'.join(lines[before:after])


def test_every_figure_table_names_the_command_that_prints_it():
    missing = [f'{page.name}:{line + 1}' for page in sorted(DOCS.glob('*.md'))
               for line, section in _figure_tables(page.read_text())
               if not COMMAND.search(section)]
    assert not missing, f'figure tables whose section names no command: {missing}'


def test_the_check_sees_a_table_without_its_command():
    text = '# Page\n\nSome figures:\n\n| a | b |\n|---|---|\n| 1.5 | 2 of 3 |\n'
    assert [not COMMAND.search(section) for _, section in _figure_tables(text)] == [True]
    named = text.replace('Some figures:', '`python -m mpc_walking.sim.trials` prints:')
    assert [not COMMAND.search(section) for _, section in _figure_tables(named)] == [False]
