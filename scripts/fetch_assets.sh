#!/usr/bin/env bash
# Fetch the third-party browser assets the book serves itself, so that math and
# widgets render with no network: MathJax 3 and the ipywidgets HTML manager
# (with require.js).  They come from the npm registry at set-up and land in the
# git-ignored folder _vendor/static/, which the build copies to the site root
# (html_extra_path, set by book/_ext/offline_assets.py).  Never commit them.
set -euo pipefail
cd "$(dirname "$0")/.."
dest=_vendor/static
stamp="$dest/.assets-v3"
if [ -f "$stamp" ]; then
  echo "offline assets: already present in $dest"
  exit 0
fi
command -v npm >/dev/null || { echo "offline assets: npm not found; install Node.js/npm (Debian: apt-get install npm)" >&2; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
( cd "$tmp" && npm pack --silent mathjax@3.2.2 @jupyter-widgets/html-manager@1.0.6 requirejs@2.3.7 >/dev/null )
hm="$dest/book/@jupyter-widgets/html-manager/dist"  # fonts load relative to the page (book/*.html)
rm -rf "$dest" && mkdir -p "$dest/mathjax" "$dest/widgets" "$hm"
for t in "$tmp"/*.tgz; do mkdir -p "$tmp/x/$(basename "$t" .tgz)"; tar -xzf "$t" -C "$tmp/x/$(basename "$t" .tgz)"; done
mj="$tmp/x/mathjax-3.2.2/package/es5"
cp "$mj/tex-mml-chtml.js" "$dest/mathjax/"
mkdir -p "$dest/mathjax/output/chtml/fonts" "$dest/mathjax/input/tex"
cp -r "$mj/output/chtml/fonts/woff-v2" "$dest/mathjax/output/chtml/fonts/"
cp -r "$mj/input/tex/extensions" "$dest/mathjax/input/tex/"
cp -r "$mj/ui" "$mj/a11y" "$dest/mathjax/"
dist="$tmp"/x/jupyter-widgets-html-manager-1.0.6/package/dist
cp "$dist"/embed-amd.js "$dist"/*.woff "$dist"/*.woff2 "$dist"/*.ttf "$dist"/*.eot "$dist"/*.svg "$hm/"
cp "$tmp"/x/requirejs-2.3.7/package/require.js "$dest/widgets/"
touch "$stamp"
echo "offline assets: MathJax 3.2.2, html-manager 1.0.6, require.js 2.3.7 -> $dest ($(du -sh "$dest" | cut -f1))"
