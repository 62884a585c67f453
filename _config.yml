# Jupyter Book 1 configuration.  The repository root is the source folder.
title: "Policy Gradients, Derived and Verified"
author: "The course_lib authors"
copyright: "2026, The course_lib authors"
logo: ""
only_build_toc_files: true
exclude_patterns: [".venv/*", "_build/*", "_vendor/*", ".pytest_cache/*", "**.ipynb_checkpoints",
                   "README.md", "tests/*", "benchmarks/*", "course_lib/*", "scripts/*", ".ci/*",
                   "node_modules/*"]

execute:
  # "force": the cache hashes notebook code only and would miss changes in course_lib.
  execute_notebooks: force
  timeout: 300
  allow_errors: false
  stderr_output: show

parse:
  myst_enable_extensions:
    - amsmath
    - dollarmath
    - colon_fence
    - deflist
    - linkify
    - substitution
  myst_dmath_double_inline: true

bibtex_bibfiles:
  - book/references.bib

latex:
  latex_documents:
    targetname: book.tex

repository:
  url: https://github.com/course-lib/policy-gradient-book
  path_to_book: ""
  branch: main

launch_buttons:
  notebook_interface: jupyterlab
  binderhub_url: ""
  colab_url: ""
  thebe: false

html:
  favicon: book/_static/favicon.png
  use_repository_button: true
  use_issues_button: false
  use_edit_page_button: false
  use_download_button: true
  use_fullscreen_button: true
  home_page_in_navbar: true
  extra_footer: "Every number in this book is recomputed by <code>make book</code>; every notebook is re-executed by <code>make test</code>."

sphinx:
  local_extensions:
    offline_assets: book/_ext
  extra_extensions:
    - sphinx_proof
    - sphinx_exercise
  config:
    nb_execution_raise_on_error: true
    nb_execution_show_tb: true
    math_numfig: true
    numfig: true
    math_eqref_format: "({number})"
    proof_minimal_theme: false
    bibtex_reference_style: author_year
    bibtex_default_style: plain
    suppress_warnings: ["mystnb.unknown_mime_type"]
    html_show_copyright: true
    html_context:
      default_mode: light
    mathjax3_config:
      tex:
        macros:
          E: "\\mathbb{E}"
          R: "\\mathbb{R}"
