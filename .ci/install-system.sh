#!/usr/bin/env bash
# Installs the Debian packages foamcouple needs (as root); only checks when they are already there.
# openfoam (+ openmpi-bin for --np, openfoam-examples for the DPMFoam peer benchmark): the gas solver; g++ + dpkg-dev: build the fvOption library against 'apt-get source openfoam';
# paraview + python3-paraview: pvbatch opens case.foam and the particle series in the smoke tests; xvfb: the
# X server Debian's ParaView 5.11 needs to render (xvfb-run -a pvbatch paraview_scene.py --screenshot).
# chromium: the headless browser the report.html test opens the one-page reports in.
set -euo pipefail

# The deb-src entry 'apt-get source openfoam' needs, derived from the machine's own apt sources: every
# enabled 'deb' entry of this Debian release (suites '<codename>' and '<codename>-*'), with the same URIs,
# suites, components and Signed-By, as 'deb-src' (deb822). So it follows whatever mirror the machine uses.
# FOAMCOUPLE_APT_ETC and FOAMCOUPLE_OS_RELEASE point it at other files (tests).
derive_deb_src() {
  local etc="${FOAMCOUPLE_APT_ETC:-/etc/apt}" codename f
  codename="$(. "${FOAMCOUPLE_OS_RELEASE:-/etc/os-release}" 2>/dev/null && echo "${VERSION_CODENAME:-}")"
  [ -n "$codename" ] || return 1
  local files=()
  [ -f "$etc/sources.list" ] && files+=("$etc/sources.list")
  for f in "$etc"/sources.list.d/*.list "$etc"/sources.list.d/*.sources; do
    [ -f "$f" ] && files+=("$f")
  done
  [ ${#files[@]} -gt 0 ] || return 1
  awk -v codename="$codename" '
    function keep(suites,   n, i, a, out) {
      n = split(suites, a, /[ \t]+/); out = ""
      for (i = 1; i <= n; i++) if (a[i] == codename || index(a[i], codename "-") == 1) out = out (out == "" ? "" : " ") a[i]
      return out
    }
    function emit(uris, suites, comps, signed,   s, key) {
      s = keep(suites)
      if (s == "" || uris == "" || comps == "") return
      key = uris "|" s "|" comps
      if (key in seen) return
      seen[key] = 1
      if (emitted++) print ""
      print "Types: deb-src"; print "URIs: " uris; print "Suites: " s; print "Components: " comps
      if (signed != "") print "Signed-By: " signed
    }
    function flush() {
      if (types ~ /(^|[ \t])deb([ \t]|$)/ && tolower(enabled) !~ /^no/) emit(uris, suites, comps, signed)
      types = uris = suites = comps = signed = enabled = last = ""
    }
    FNR == 1 { flush(); deb822 = (FILENAME ~ /\.sources$/) }
    deb822 {
      if ($0 ~ /^[ \t]*#/) next
      if ($0 ~ /^[ \t]*$/) { flush(); next }
      if ($0 ~ /^[ \t]/) { if (last == "signed-by") signed = signed "\n" $0; next }
      i = index($0, ":"); if (i == 0) next
      field = tolower(substr($0, 1, i - 1)); value = substr($0, i + 1); gsub(/^[ \t]+|[ \t]+$/, "", value)
      last = field
      if (field == "types") types = value; else if (field == "uris") uris = value
      else if (field == "suites") suites = value; else if (field == "components") comps = value
      else if (field == "signed-by") signed = value; else if (field == "enabled") enabled = value
      next
    }
    {
      line = $0; sub(/#.*/, "", line)
      if (line !~ /^[ \t]*deb[ \t]/) next
      signed = ""
      if (match(line, /\[[^]]*\]/)) {
        opts = substr(line, RSTART + 1, RLENGTH - 2); line = substr(line, 1, RSTART - 1) " " substr(line, RSTART + RLENGTH)
        if (match(opts, /signed-by=[^ \t]+/)) signed = substr(opts, RSTART + 10, RLENGTH - 10)
      }
      n = split(line, a, /[ \t]+/); m = 0
      for (i = 1; i <= n; i++) if (a[i] != "") t[++m] = a[i]
      comps = ""; for (i = 4; i <= m; i++) comps = comps (comps == "" ? "" : " ") t[i]
      emit(t[2], t[3], comps, signed)
      signed = ""
    }
    END { flush() }
  ' "${files[@]}"
}

if [ "${1:-}" = "--print-deb-src" ]; then derive_deb_src; exit $?; fi

need=()
for pkg in openfoam openfoam-examples openmpi-bin g++ dpkg-dev paraview python3-paraview xvfb chromium; do
  dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || need+=("$pkg")
done
src_list=/etc/apt/sources.list.d/foamcouple-src.sources
added_src=0
if ! grep -rqsE '^(Types:.*deb-src|deb-src )' /etc/apt/sources.list /etc/apt/sources.list.d/; then
  if [ "$(id -u)" -ne 0 ]; then echo "foamcouple: need root to add a deb-src entry ($src_list)" >&2; exit 2; fi
  entries="$(derive_deb_src)" || entries=""
  if [ -z "$entries" ]; then
    echo "foamcouple: no enabled 'deb' entry for this Debian release in /etc/apt to derive a deb-src entry from; add one for 'apt-get source openfoam'" >&2
    exit 2
  fi
  printf '%s\n' "$entries" > "$src_list"
  added_src=1
fi
if [ ${#need[@]} -gt 0 ] || [ $added_src -eq 1 ]; then
  if [ "$(id -u)" -ne 0 ]; then echo "foamcouple: missing Debian packages ${need[*]}; run 'sudo make system'" >&2; exit 2; fi
  echo "foamcouple: installing ${need[*]:-(deb-src index)}"
  apt-get update -qq
  [ ${#need[@]} -gt 0 ] && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${need[@]}" >/dev/null
fi
exit 0
