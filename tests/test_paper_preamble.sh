#!/usr/bin/env bash
# The paper's exact preamble (paper/paper.tex up to \begin{document}, read
# from the file, never copied) compiles with the TeX that pipeline/deps.sh
# installs, and its text is set in Latin Modern.  This is what fails on a
# fresh machine when a LaTeX package comes from a Debian package deps.sh does
# not name: the paper is the last stage of `make all`, an hour after its start.
set -u
n=0; fail=0
ok() { n=$((n+1)); if [ "$1" = 0 ]; then echo "ok $n - $2"; else echo "not ok $n - $2"; fail=1; fi; }
T=$(mktemp -d); trap 'rm -rf "$T"' EXIT
src=paper/paper.tex
grep -q '^\\begin{document}' "$src"; ok $? "$src has a \\begin{document} line"
# The two generated inputs become stubs: the run's macros are not the
# preamble's business, and \FigDir points at the scratch folder.
sed -n '1,/^\\begin{document}/p' "$src" \
  | sed -e 's|^\\input{numbers.tex}|\\newcommand{\\RunName}{preamble-test}|' \
        -e "s|^\\\\input{figdir.tex}|\\\\newcommand{\\\\FigDir}{$T}|" > "$T/pre.tex"
cat >> "$T/pre.tex" <<'TEX'
\maketitle
\section{Text}
Body text with \textbf{bold}, \emph{emphasis}, \texttt{typewriter},
$\alpha = 10^{-6}$, $\mu$m and \NotAvailable.
\begin{table}[h]\centering
\begin{tabular}{lr}\toprule a & 1\\\midrule b & 2\\\bottomrule\end{tabular}
\end{table}
\end{document}
TEX
( cd "$T" && pdflatex -interaction=nonstopmode -halt-on-error pre.tex > latex.log 2>&1 ); st=$?
[ $st = 0 ] || grep -A2 '^!' "$T/latex.log" | head -5
ok $st "the paper's preamble compiles (pdflatex -halt-on-error)"
[ -s "$T/pre.pdf" ]; ok $? "it writes a PDF"
# T1 text in Computer Modern would be bitmap fonts (cm-super absent): the
# fonts must be Latin Modern's Type 1 faces.
fonts=$(pdffonts "$T/pre.pdf" 2>/dev/null | awk 'NR > 2 {print $1, $2}')
echo "$fonts" | grep -q 'LMRoman10-Regular' ; ok $? "the body is set in Latin Modern ($(echo $fonts | tr '\n' ' '))"
! echo "$fonts" | grep -q 'Type 3'; ok $? "no bitmap (Type 3) fonts"
echo "1..$n"
exit $fail
