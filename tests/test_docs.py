"""The docs site builds with mkdocs --strict (a broken link, a page missing from the
navigation, a docstring mkdocstrings cannot read fail it), and every built-in method has its
page."""

import dataclasses
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.slow
def test_the_docs_site_builds_strictly_and_offline(tmp_path):
    pytest.importorskip("mkdocs")
    site = tmp_path / "site"
    env = {**os.environ, "NO_MKDOCS_2_WARNING": "1"}
    result = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(site)],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    card = (site / "environment" / "index.html").read_text(encoding="utf-8")
    assert "Observation Space" in card  # the environment's card, from its docstring
    assert (site / "api" / "index.html").stat().st_size > 10_000


def test_every_builtin_method_has_a_page_naming_its_kind():
    from navbench.registry import BUILTIN_METHODS, settings_class

    index = (ROOT / "docs" / "methods" / "index.md").read_text(encoding="utf-8")
    for spec in BUILTIN_METHODS:
        page = (ROOT / "docs" / "methods" / f"{spec.name}.md").read_text(encoding="utf-8")
        assert page.startswith(f"# `{spec.name}`"), spec.name
        assert f"**Kind**: {spec.kind}" in page and "**Reference**" in page, spec.name
        assert f"[`{spec.name}`]({spec.name}.md)" in index, spec.name
        # Its settings, as --option sets them: every field of its settings class, and no other.
        fields = [f.name for f in dataclasses.fields(settings_class(spec))]
        lines = [line for line in page.splitlines() if line.startswith("**Settings**")]
        if not fields:
            assert lines == [], spec.name
            continue
        (line,) = lines
        assert f"`--option {spec.name}.FIELD=VALUE`" in line, spec.name
        assert re.findall(r"`(\w+)` \(", line) == fields, spec.name
