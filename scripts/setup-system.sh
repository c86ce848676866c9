#!/usr/bin/env bash
# System packages mirror uses: WordNet (learner, language priors), OpenCV's sample videos (a real
# video for perception tests), tmux (REPL terminal test), chromium (report page test), PostgreSQL
# (the tree bank's server backend; its test starts a throwaway server with initdb/pg_ctl).
# Installs what is missing when run as root with apt-get; otherwise says what to install.
set -u
need=()
[ -f /usr/share/wordnet/index.sense ] || need+=(wordnet-base wordnet-sense-index)
[ -d /usr/share/doc/opencv-doc/examples/data ] || need+=(opencv-doc)
command -v tmux >/dev/null 2>&1 || need+=(tmux)
command -v chromium >/dev/null 2>&1 || need+=(chromium)
{ command -v initdb >/dev/null 2>&1 || ls /usr/lib/postgresql/*/bin/initdb >/dev/null 2>&1; } || need+=(postgresql)
[ ${#need[@]} -eq 0 ] && exit 0
if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
  echo "setup: installing system packages: ${need[*]}"
  if ! apt-get install -y -qq "${need[@]}" >/dev/null 2>&1; then
    apt-get update -qq >/dev/null 2>&1 && apt-get install -y -qq "${need[@]}" >/dev/null 2>&1 \
      || echo "setup: warning: could not install ${need[*]}; tests that need them will skip"
  fi
else
  echo "setup: please install the Debian packages: ${need[*]} (tests that need them will skip)"
fi
exit 0
