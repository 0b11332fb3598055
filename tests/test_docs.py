# SPDX-License-Identifier: GPL-3.0-or-later
"""The documentation: the README stays short and links to the docs, and every relative link
in README.md and docs/*.md reaches an existing file (and heading).  Plain Python: no Blender."""

import pathlib
import re

REPO = pathlib.Path(__file__).resolve().parent.parent
README = REPO / 'README.md'
README_MAX_LINES = 250
REQUIRED_DOCS = ('docs/performance.md', 'docs/accuracy.md', 'docs/paper.md', 'docs/development.md')

FENCE = re.compile(r'^ {0,3}(```|~~~).*?^ {0,3}\1[^\n]*$', re.MULTILINE | re.DOTALL)
CODE_SPAN = re.compile(r'(`+)(?:(?!\1).)+?\1', re.DOTALL)
LINK = re.compile(r'\[([^\]\n]*)\]\(\s*<?([^)\s>]+)>?(?:\s+"[^"]*")?\s*\)')
HEADING = re.compile(r'^ {0,3}#{1,6}[ \t]+(.+?)[ \t#]*$', re.MULTILINE)
EXTERNAL = re.compile(r'^(?:https?:|mailto:)', re.IGNORECASE)


def markdown_files():
    return [README] + sorted((REPO / 'docs').glob('*.md'))


def prose(text):
    """The text without fenced code blocks and code spans, where nothing is a link or a heading."""
    return CODE_SPAN.sub('', FENCE.sub('', text))


def slugify(heading):
    """GitHub's anchor for a heading: lowercase, punctuation but '-' and '_' dropped, spaces to '-'."""
    text = re.sub(r'<[^>]+>', '', heading).strip().lower()
    text = re.sub(r'[^\w\- ]', '', text)
    return text.replace(' ', '-')


def anchors(path):
    """The anchors of a file's headings, numbered as GitHub numbers repeated ones."""
    found, seen = set(), {}
    for match in HEADING.finditer(FENCE.sub('', path.read_text(encoding='utf-8'))):
        heading = re.sub(r'\[([^\]]*)\]\([^)]*\)', r'\1', match.group(1))   # a link in a heading: its text
        slug = slugify(heading.replace('`', ''))
        count = seen.get(slug, 0)
        seen[slug] = count + 1
        found.add(slug if count == 0 else f"{slug}-{count}")
    return found


def relative_links(path):
    """(line, target) of each Markdown link (or image) in ``path`` that is not http(s): or mailto:."""
    text = prose(path.read_text(encoding='utf-8'))
    for match in LINK.finditer(text):
        target = match.group(2)
        if not EXTERNAL.match(target):
            yield text.count('\n', 0, match.start()) + 1, target


def broken_links(path):
    """Messages for the relative links of ``path`` whose file, or heading, does not exist."""
    problems = []
    for line, target in relative_links(path):
        file_part, _, anchor = target.partition('#')
        destination = (path.parent / file_part).resolve() if file_part else path
        where = f"{path.relative_to(REPO) if path.is_relative_to(REPO) else path}:{line}: {target}"
        if not destination.exists():
            problems.append(f"{where}: no such file")
        elif anchor:
            if destination.suffix != '.md' or anchor not in anchors(destination):
                problems.append(f"{where}: no heading #{anchor} in {destination.name}")
    return problems


def test_readme_is_at_most_250_lines():
    lines = len(README.read_text(encoding='utf-8').splitlines())
    assert lines <= README_MAX_LINES, f"README.md has {lines} lines, more than {README_MAX_LINES}"


def test_every_relative_link_reaches_a_file_and_heading():
    files = markdown_files()
    assert len(files) > 1 and all(path.exists() for path in files)
    problems = [problem for path in files for problem in broken_links(path)]
    assert not problems, "broken links:\n" + "\n".join(problems)


def test_readme_links_to_each_doc():
    targets = {target.partition('#')[0] for _, target in relative_links(README)}
    missing = [doc for doc in REQUIRED_DOCS if doc not in targets]
    assert not missing, f"README.md does not link to {', '.join(missing)}"
    for doc in REQUIRED_DOCS:
        assert (REPO / doc).is_file(), doc


def test_the_checker_finds_broken_links(tmp_path):
    """The link check itself fails where it should: a missing file, a missing heading."""
    (tmp_path / 'other.md').write_text("# A Heading, with punctuation!\n\n## Twice\n\n## Twice\n")
    page = tmp_path / 'page.md'
    page.write_text("[ok](other.md) [ok](other.md#a-heading-with-punctuation) [ok](other.md#twice-1)\n"
                    "[ok](#local) [web](https://example.com/x.md) [mail](mailto:a@b.c)\n"
                    "`[code](missing.md)`\n\n```\n[fenced](missing.md)\n```\n\n## Local\n\n"
                    "[gone](missing.md) ![gone](images/missing.png) [bad anchor](other.md#nowhere)\n")
    problems = broken_links(page)
    assert len(problems) == 3, problems
    assert any('missing.md: no such file' in problem for problem in problems)
    assert any('missing.png: no such file' in problem for problem in problems)
    assert any('no heading #nowhere' in problem for problem in problems)
    assert slugify("Targets, and why some are missed") == "targets-and-why-some-are-missed"
    assert slugify("engine/\\_\\_init\\_\\_.py") == "engine__init__py"
