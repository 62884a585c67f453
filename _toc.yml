# Parts with captions; later chapters slot into their part.
format: jb-book
root: book/intro
parts:
  - caption: "Part I: Foundations"
    chapters:
      - file: book/01_rl_problem
      - file: book/02_finite_mdps
  - caption: "Reference"
    chapters:
      - file: book/notation
      - file: book/glossary
      - file: book/bibliography
