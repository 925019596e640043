#!/usr/bin/env bash
# Provides the upstream YADE source headers of one tagged version in a cache outside the repository and prints
# the folder to use as include root (it holds core/, lib/, pkg/).
#
#   cmake/yade_headers.sh [TAG [COMMIT]]      (defaults: 2023.02a d081c80d051b7a4aa60e2ffaa18353e1a9a9fa60)
#
# Sources, in this order:
#   1. the cache, if it already holds TAG at COMMIT;
#   2. YADE_SOURCE_DIR: an upstream source tree (a git checkout at COMMIT, or a tree this script made);
#   3. YADE_GIT: a local git directory (bare or not) holding TAG: `git --git-dir=DIR archive TAG`;
#   4. a shallow clone of https://gitlab.com/yade-dev/trunk.git at TAG (needs the network).
# Whatever the source, TAG must resolve to COMMIT; anything else is refused.
# Cache: ${YADE_CONCRETE_CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/yade-concrete}/yade-TAG.
set -euo pipefail

tag=${1:-2023.02a}
commit=${2:-d081c80d051b7a4aa60e2ffaa18353e1a9a9fa60}
upstream=https://gitlab.com/yade-dev/trunk.git
cache_root=${YADE_CONCRETE_CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/yade-concrete}
dest=$cache_root/yade-$tag
stamp=.yade-concrete-source
keep=(core lib pkg/common pkg/dem)

die() { echo "yade_headers: $*" >&2; exit 1; }
have_cache() { [ -f "$dest/$stamp" ] && [ "$(sed -n 1p "$dest/$stamp")" = "$commit" ]; }

if have_cache; then echo "$dest"; exit 0; fi
if [ -e "$dest" ]; then
	found=$(sed -n 1p "$dest/$stamp" 2>/dev/null || echo "no stamp")
	die "the cache $dest holds another source ($found), not $tag at $commit: remove it and run again"
fi

mkdir -p "$cache_root"
tmp=$(mktemp -d "$cache_root/.incoming.XXXXXX")
trap 'rm -rf "$tmp"' EXIT

from_tree() { # copy the kept header folders of a source tree into $tmp/src
	local src=$1 d
	mkdir -p "$tmp/src"
	for d in "${keep[@]}"; do
		[ -d "$src/$d" ] || die "$src has no $d/: not a YADE source tree"
		mkdir -p "$tmp/src/$(dirname "$d")"
		cp -r "$src/$d" "$tmp/src/$d"
	done
}

if [ -n "${YADE_SOURCE_DIR:-}" ]; then
	[ -d "$YADE_SOURCE_DIR" ] || die "YADE_SOURCE_DIR=$YADE_SOURCE_DIR is not a folder"
	if found=$(git -C "$YADE_SOURCE_DIR" rev-parse HEAD 2>/dev/null); then :;
	elif [ -f "$YADE_SOURCE_DIR/$stamp" ]; then found=$(sed -n 1p "$YADE_SOURCE_DIR/$stamp");
	else die "YADE_SOURCE_DIR=$YADE_SOURCE_DIR is neither a git checkout nor a tree made by this script: its version cannot be checked against $tag ($commit)"; fi
	[ "$found" = "$commit" ] || die "YADE_SOURCE_DIR=$YADE_SOURCE_DIR is at commit $found, not $tag ($commit): refused"
	from_tree "$YADE_SOURCE_DIR"
	how="YADE_SOURCE_DIR=$YADE_SOURCE_DIR"
elif [ -n "${YADE_GIT:-}" ]; then
	git --git-dir="$YADE_GIT" rev-parse --git-dir >/dev/null 2>&1 || die "YADE_GIT=$YADE_GIT is not a git directory"
	found=$(git --git-dir="$YADE_GIT" rev-parse --verify -q "refs/tags/$tag^{commit}" || true)
	[ -n "$found" ] || die "YADE_GIT=$YADE_GIT has no tag $tag"
	[ "$found" = "$commit" ] || die "tag $tag in YADE_GIT=$YADE_GIT is commit $found, not the known $commit: refused"
	mkdir -p "$tmp/src"
	git --git-dir="$YADE_GIT" archive "$commit" "${keep[@]}" | tar -x -C "$tmp/src"
	how="YADE_GIT=$YADE_GIT"
else
	echo "yade_headers: no cache at $dest, no YADE_SOURCE_DIR, no YADE_GIT: cloning $upstream at $tag" >&2
	if ! GIT_TERMINAL_PROMPT=0 timeout 300 git clone -q --depth 1 --branch "$tag" "$upstream" "$tmp/clone" 2>"$tmp/err"; then
		die "cannot clone $upstream ($(tail -n 1 "$tmp/err")). Without network set YADE_GIT to a local git directory holding tag $tag, or YADE_SOURCE_DIR to a source tree at $commit, and run again"
	fi
	found=$(git -C "$tmp/clone" rev-parse HEAD)
	[ "$found" = "$commit" ] || die "upstream tag $tag is commit $found, not the known $commit: refused"
	from_tree "$tmp/clone"
	how=$upstream
fi

# headers only: the build compiles nothing of YADE's
find "$tmp/src" -type f ! \( -name '*.hpp' -o -name '*.h' -o -name '*.ipp' -o -name '*.inl' \) -delete
printf '%s\n%s\n%s\n' "$commit" "$tag" "$how" >"$tmp/src/$stamp"
mv "$tmp/src" "$dest"
echo "yade_headers: $tag ($commit) headers from $how in $dest" >&2
echo "$dest"
