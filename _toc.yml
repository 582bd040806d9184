# Table of contents (Jupyter Book 1, jb-book format).
# To add a chapter, insert ONE line `- file: book/<name>` (no extension) in the
# chapter block below, in the order of the book; keep api and bibliography last.
format: jb-book
root: book/intro
chapters:
# --- chapters ---
- file: book/grubler
- file: book/analyze_your_own
- file: book/five_point_contact
- file: book/shaky_truss
- file: book/four_fourbars
- file: book/bricard_trihedral
- file: book/bricard_line_symmetric
- file: book/homokinetic
- file: book/tilings
- file: book/corrections
- file: book/performance
# --- back matter (keep last) ---
- file: book/catalogue
- file: book/api
- file: book/bibliography
