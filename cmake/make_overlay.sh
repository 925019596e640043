#!/usr/bin/env bash
# An overlay YADE_PREFIX: symlinks to YADE's own lib*.so and py/, plus the plugin, so that `yade` (whose
# yade.config.libDir follows $YADE_PREFIX) loads the plugin beside its own libraries without installing it.
#   make_overlay.sh YADE_LIBDIR OVERLAY_LIBDIR PLUGIN.so
set -euo pipefail
src=$1 dst=$2 plugin=$3
rm -rf "$dst"
mkdir -p "$dst"
for f in "$src"/lib*.so; do
	case $(basename "$f") in libyade_concrete*) continue ;; esac # an installed copy of the plugin: the build's own wins
	ln -s "$f" "$dst/$(basename "$f")"
done
ln -s "$src/py" "$dst/py"
ln -s "$(readlink -f "$plugin")" "$dst/$(basename "$plugin")"
