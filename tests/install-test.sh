#!/usr/bin/env bash
# The Debian package, checked as a distribution would check it and used as a user would:
# builds the .deb (and its -dbgsym) from BUILD_DIR, runs lintian (no errors, no warnings),
# unpacks it into a scratch root, validates the desktop entry, the AppStream data and the MIME
# types, reads the manual pages by name, and converts files with the unpacked programs only
# (their modules found where the package puts them, not in the build tree).
# Usage: install-test.sh BUILD_DIR
set -uo pipefail
build=$(cd "$1" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
need() { command -v "$1" >/dev/null || { echo "FAIL: $1 is not installed (./dev.sh installs it)"; exit 1; }; }
for tool in cpack lintian dpkg-deb desktop-file-validate appstreamcli update-mime-database man readelf; do need "$tool"; done

version=$(sed -n 's/^set(CPACK_PACKAGE_VERSION "\(.*\)")$/\1/p' "$build/CPackConfig.cmake")
[ -n "$version" ] || { echo "FAIL: no version in $build/CPackConfig.cmake"; exit 1; }

echo "== building the package"
if ! cpack --config "$build/CPackConfig.cmake" -G DEB -B "$work/pkg" >"$work/cpack.log" 2>&1; then
    cat "$work/cpack.log"; echo "FAIL: cpack"; exit 1
fi
deb=$work/pkg/voxsmith_${version}_amd64.deb
ddeb=$work/pkg/voxsmith-dbgsym_${version}_amd64.ddeb
[ -f "$deb" ] || { ls "$work/pkg"; echo "FAIL: no $(basename "$deb")"; exit 1; }
[ -f "$ddeb" ] || fail "no debug symbols package $(basename "$ddeb")"

echo "== lintian"
# --pedantic: also the tags Debian does not insist on; every one that is shown counts.
if ! lintian --allow-root --pedantic --display-info --fail-on error,warning,info,pedantic "$deb" "$ddeb" >"$work/lintian.log" 2>&1 ||
    grep -q '^[EWIP]: ' "$work/lintian.log"; then
    cat "$work/lintian.log"; fail "lintian reports tags"
fi

echo "== package fields"
fields=$(dpkg-deb --field "$deb")
echo "$fields" | grep -q '^Section: graphics$' || fail "section is not graphics"
echo "$fields" | grep -q '^Priority: optional$' || fail "priority is not optional"
echo "$fields" | grep -q '^Maintainer: .* <[^@ ]\+@[^@ ]\+>$' || fail "Maintainer has no address"
echo "$fields" | grep -q '^Depends: .*libqt6widgets6' || fail "Depends lacks the Qt libraries (shlibdeps)"
[ "$(dpkg-deb --field "$deb" Description | wc -l)" -ge 5 ] || fail "the extended description is short"
[ -z "$(dpkg-deb --ctrl-tarfile "$deb" | tar t | grep -E 'postinst|postrm|preinst|prerm')" ] || fail "maintainer scripts in the package"

echo "== unpacking"
root=$work/root
dpkg-deb -x "$deb" "$root"
share=$root/usr/share

desktop-file-validate "$share/applications/org.voxsmith.Voxsmith.desktop" || fail "desktop entry"
appstreamcli validate --no-net "$share/metainfo/org.voxsmith.Voxsmith.metainfo.xml" || fail "AppStream metainfo"

# One source of release notes: the changelog and AppStream's newest release are this version.
zcat "$share/doc/voxsmith/changelog.gz" | head -1 | grep -q "^voxsmith ($version) " || fail "changelog.gz does not start with $version"
grep -q "<release version=\"$version\"" "$share/metainfo/org.voxsmith.Voxsmith.metainfo.xml" || fail "AppStream lacks release $version"
head -1 "$share/doc/voxsmith/copyright" | grep -q '^Format: https://www.debian.org/doc/packaging-manuals/copyright-format/1.0/' ||
    fail "copyright is not machine-readable"

echo "== file associations"
# Every type the desktop entry opens is known: by the system, or by the package's own MIME file.
update-mime-database "$share/mime" 2>/dev/null || fail "update-mime-database on the package's types"
types=$(sed -n 's/^MimeType=//p' "$share/applications/org.voxsmith.Voxsmith.desktop" | tr ';' '\n' | sed '/^$/d')
for t in $types; do
    grep -q "^$t\$" "$share/mime/types" || [ -f "/usr/share/mime/$t.xml" ] || fail "MIME type $t is declared but defined nowhere"
    grep -q "<mediatype>$t</mediatype>" "$share/metainfo/org.voxsmith.Voxsmith.metainfo.xml" || fail "AppStream does not provide $t"
done
for ext in vdb vox binvox ply; do
    grep -q ":\*\.$ext$" "$share/mime/globs2" || fail "no MIME type for *.$ext"
done

echo "== manual pages"
cli_help=$("$root/usr/bin/voxsmith-cli" --help) || fail "voxsmith-cli --help"
for page in voxsmith voxsmith-cli; do
    text=$(MANPATH=$share/man MANWIDTH=100 man -P cat "$page" 2>"$work/man.err") || { cat "$work/man.err"; fail "man $page"; continue; }
    [ -s "$work/man.err" ] && { cat "$work/man.err"; fail "man $page warns"; }
    echo "$text" | grep -q "^NAME" || fail "man $page has no NAME"
done
man_cli=$(MANPATH=$share/man MANWIDTH=200 man -P cat voxsmith-cli 2>/dev/null)
for option in $(grep -o -- '--[a-z][a-z-]*' <<<"$cli_help" | sort -u); do
    grep -q -- "$option" <<<"$man_cli" || fail "man voxsmith-cli lacks $option"
done

echo "== the unpacked programs"
env -u VOXSMITH_MODULE_DIR "$root/usr/bin/voxsmith-cli" --version | grep -qx "voxsmith-cli $version" || fail "voxsmith-cli --version"
env -u DISPLAY -u WAYLAND_DISPLAY "$root/usr/bin/voxsmith" --version | grep -qx "Voxsmith $version" || fail "voxsmith --version without a display"
debug_files=$(dpkg-deb -c "$ddeb")
for elf in "$root/usr/bin/"* "$root"/usr/lib/*/voxsmith/*.so; do
    ldd "$elf" | grep -q 'not found' && fail "$(basename "$elf"): unresolved libraries"
    readelf -d "$elf" | grep -E 'RPATH|RUNPATH' | grep -q "$build" && fail "$(basename "$elf") points into the build tree"
    # Stripped, with its symbols in the -dbgsym package under its build id.
    id=$(readelf -n "$elf" | sed -n 's/.*Build ID: //p')
    [ -n "$id" ] && grep -q "usr/lib/debug/.build-id/${id:0:2}/${id:2}.debug$" <<<"$debug_files" || fail "no debug symbols for $(basename "$elf")"
done

# A PLY goes through the import module (assimp), a .vdb through the OpenVDB module: both must
# come from the unpacked tree.
cat >"$work/tetra.ply" <<'EOF'
ply
format ascii 1.0
element vertex 4
property float x
property float y
property float z
element face 4
property list uchar int vertex_indices
end_header
0 0 0
1 0 0
0 1 0
0 0 1
3 0 2 1
3 0 1 3
3 0 3 2
3 1 2 3
EOF
run_unpacked() { (cd "$work" && env -u VOXSMITH_MODULE_DIR LD_DEBUG=files LD_DEBUG_OUTPUT="$work/ld" "$root/usr/bin/voxsmith-cli" "$@"); }
loaded_from() { cat "$work"/ld.* 2>/dev/null | grep -o "file=[^ ]*$1" | sed 's/^file=//' | sort -u; rm -f "$work"/ld.*; }
run_unpacked voxelize tetra.ply -r 16 -o tetra.vdb --backend cpu || fail "the unpacked voxsmith-cli could not voxelize a PLY"
# assimp runs in the import helper, which the package puts beside the modules.
helper=$(cat "$work"/ld.* 2>/dev/null | grep -o 'initialize program: [^ ]*voxsmith-import-helper' | sed 's/^initialize program: //' | sort -u)
[ -n "$helper" ] && [ "${helper#"$root"/}" != "$helper" ] || fail "the import helper ran from '${helper:-nowhere}', not the unpacked tree"
where=$(loaded_from libvoxsmith-import.so)
[ -n "$where" ] && [ "${where#"$root"/}" != "$where" ] || fail "import module loaded from '${where:-nowhere}', not the unpacked tree"
rm -f "$work"/ld.*
run_unpacked convert tetra.vdb -o tetra.vox || fail "the unpacked voxsmith-cli could not read its .vdb"
# OpenVDB reads in the .vdb helper, beside the modules too.
helper=$(cat "$work"/ld.* 2>/dev/null | grep -o 'initialize program: [^ ]*voxsmith-vdb-helper' | sed 's/^initialize program: //' | sort -u)
[ -n "$helper" ] && [ "${helper#"$root"/}" != "$helper" ] || fail "the .vdb helper ran from '${helper:-nowhere}', not the unpacked tree"
rm -f "$work"/ld.*
[ -s "$work/tetra.vox" ] || fail "no .vox written"
# A level set is written with OpenVDB's tools, in the OpenVDB module.
run_unpacked voxelize tetra.ply -r 16 -o tetra-ls.vdb --vdb levelset --backend cpu || fail "the unpacked voxsmith-cli could not write a level set"
where=$(loaded_from libvoxsmith-openvdb.so)
[ -n "$where" ] && [ "${where#"$root"/}" != "$where" ] || fail "OpenVDB module loaded from '${where:-nowhere}', not the unpacked tree"

if [ $failures -gt 0 ]; then
    echo "$failures check(s) failed"
    exit 1
fi
echo "install test passed: $(basename "$deb"), $(basename "$ddeb")"
