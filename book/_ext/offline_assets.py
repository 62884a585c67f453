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
# embed-amd.js loads its fonts from "@jupyter-widgets/html-manager/dist/" relative to the *page*;
# every chapter lives in book/, so the package's dist/ folder is served under book/.
EMBED = "book/@jupyter-widgets/html-manager/dist/embed-amd.js"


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


def _dedupe_scripts(app, pagename, templatename, context, doctree):
    """Drop repeated scripts (an inline script's filename is ``None`` in one copy, ``""`` in the other).

    With jupyter-book 1.0.4 / sphinx-book-theme 1.3 the sphinx-thebe and togglebutton
    set-up snippets are emitted twice, and the second ``const THEBE_JS_URL`` is a
    SyntaxError in the browser console (caught by tests/test_html.py).
    """
    seen, unique = set(), []
    for js in context.get("script_files", []):
        attrs = getattr(js, "attributes", {}) or {}
        key = (getattr(js, "filename", str(js)) or "", tuple(sorted((k, str(v)) for k, v in attrs.items())))
        if key not in seen:
            seen.add(key)
            unique.append(js)
    context["script_files"] = unique


# The ipywidgets 8 HTML manager typesets widget labels with MathJax 2's
# ``MathJax.Hub.Queue``; the book runs MathJax 3, which has no ``Hub``, so the
# manager throws "Cannot read properties of undefined (reading 'Queue')".  This
# shim maps the old call onto MathJax 3's typesetPromise once MathJax has loaded
# (deferred scripts run before DOMContentLoaded; widgets render on load).
MATHJAX2_SHIM = """
document.addEventListener('DOMContentLoaded', function () {
  var mj = window.MathJax;
  if (mj && !mj.Hub) {
    mj.Hub = {Queue: function (job) {
      var el = job && job[2];
      if (mj.typesetPromise) { mj.typesetPromise(el ? [el] : undefined).catch(function () {}); }
    }};
  }
});
"""


def setup(app):
    app.add_js_file(None, body=MATHJAX2_SHIM, priority=900)
    app.connect("config-inited", _configure, priority=900)
    app.connect("html-page-context", _dedupe_scripts, priority=900)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
