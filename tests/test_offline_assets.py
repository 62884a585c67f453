"""book/_ext/offline_assets.py: serve local MathJax/widgets when fetched, fall back to the CDN (and say so) when not."""
import importlib.util
import logging
from pathlib import Path
from types import SimpleNamespace

import pytest

ROOT = Path(__file__).resolve().parents[1]
spec = importlib.util.spec_from_file_location("offline_assets", ROOT / "book" / "_ext" / "offline_assets.py")
offline_assets = importlib.util.module_from_spec(spec)
spec.loader.exec_module(offline_assets)

CDN_MATHJAX = "https://cdn.jsdelivr.net/npm/mathjax@3/es5/tex-mml-chtml.js"


def fresh_config():
    return SimpleNamespace(html_extra_path=[], mathjax_path=CDN_MATHJAX, nb_ipywidgets_js={"https://cdn/embed.js": {}})


def test_local_assets_are_used_when_present(tmp_path, monkeypatch):
    for rel in (offline_assets.MATHJAX, offline_assets.REQUIRE, offline_assets.EMBED):
        (tmp_path / rel).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / rel).write_text("//")
    monkeypatch.setattr(offline_assets, "VENDOR", tmp_path)
    config = fresh_config()
    offline_assets._configure(None, config)
    assert config.html_extra_path == [str(tmp_path)]
    assert config.mathjax_path == "../" + offline_assets.MATHJAX
    assert list(config.nb_ipywidgets_js) == ["../" + offline_assets.REQUIRE, "../" + offline_assets.EMBED]


def test_missing_assets_fall_back_to_cdn_and_say_so(tmp_path, monkeypatch, caplog):
    monkeypatch.setattr(offline_assets, "VENDOR", tmp_path / "nothing-here")
    config = fresh_config()
    with caplog.at_level(logging.INFO):
        offline_assets._configure(None, config)
    assert config.mathjax_path == CDN_MATHJAX and config.html_extra_path == []
    assert "will load from the CDN" in caplog.text and "fetch_assets.sh" in caplog.text


def test_duplicate_inline_scripts_are_dropped():
    js = lambda filename, **attrs: SimpleNamespace(filename=filename, attributes=attrs)  # noqa: E731
    context = {"script_files": [js(None, body="const X = 1"), js("a.js"), js("", body="const X = 1"), js("a.js")]}
    offline_assets._dedupe_scripts(None, "p", "t", context, None)
    assert [(j.filename, j.attributes) for j in context["script_files"]] == [(None, {"body": "const X = 1"}), ("a.js", {})]


@pytest.mark.skipif(not (ROOT / "_build" / "html" / "index.html").exists(), reason="book not built")
def test_built_pages_point_at_local_assets():
    html = (ROOT / "_build" / "html" / "book" / "02_finite_mdps.html").read_text()
    assert "cdn.jsdelivr" not in html and "cdnjs.cloudflare" not in html
    assert 'src="../_static/../mathjax/tex-mml-chtml.js' in html
    assert (ROOT / "_build" / "html" / offline_assets.EMBED).exists()
