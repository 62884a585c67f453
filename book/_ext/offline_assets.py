"""Serve MathJax and the ipywidgets manager from the build itself.

``scripts/fetch_assets.sh`` (run by ``make book``) installs the files from the npm
registry into ``_vendor/static``.  When they are there, this extension copies them
to the root of the HTML output (``html_extra_path``) and points Sphinx's
``mathjax_path`` and MyST-NB's ``nb_ipywidgets_js`` at them, so a reader with no
network still sees typeset math and live widgets.  When they are absent the book
keeps the CDN defaults and says so on the console.

The files are deliberately *not* under ``_static``: Jupyter Book adds every
``.js`` found there to every page.
"""
from pathlib import Path

from sphinx.util import logging

logger = logging.getLogger(__name__)

VENDOR = Path(__file__).resolve().parents[2] / "_vendor" / "static"
MATHJAX = "mathjax/tex-mml-chtml.js"
REQUIRE = "widgets/require.js"
EMBED = "widgets/embed-amd.js"


def _configure(app, config):
    missing = [p for p in (MATHJAX, REQUIRE, EMBED) if not (VENDOR / p).is_file()]
    if missing:
        logger.info(
            "offline-assets: %s not found in %s; math and widgets will load from the CDN "
            "(needs network). Run scripts/fetch_assets.sh to serve them locally.",
            ", ".join(missing), VENDOR,
        )
        return
    config.html_extra_path = list(config.html_extra_path) + [str(VENDOR)]
    # Relative to the page: Sphinx resolves non-URL script paths against _static/.
    config.mathjax_path = "../" + MATHJAX
    config.nb_ipywidgets_js = {
        "../" + REQUIRE: {},
        "../" + EMBED: {"data-jupyter-widgets-cdn": "", "data-jupyter-widgets-cdn-only": ""},
    }
    logger.info("offline-assets: serving MathJax and the widget manager from %s", VENDOR)


def setup(app):
    app.connect("config-inited", _configure, priority=900)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
