#!/usr/bin/env bash
# deploy/amc certs: the folder's files and modes, subjects that agree between
# certificate and permissions, signatures that verify with openssl, keys kept
# on a second run and new with --rotate; and processes refused at start, with
# the file and the reason, for a key others may read or a certificate of
# another CA; the README's access table as amc-security prints it. Arguments: ROOT BIN_DIR.
set -euo pipefail
root="$1"
bin="$2"
tmp="$(mktemp -d /tmp/amc_certs_test.XXXXXX)"
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
certs() { "$root/deploy/amc" certs "$@" --bin-dir "$bin" >>"$tmp/certs.log" 2>&1 || { cat "$tmp/certs.log" >&2; fail "deploy/amc certs $*"; }; }
mode() { stat -c %a "$1"; }

"$root/deploy/amc" certs --bin-dir "$bin" >/dev/null 2>&1 && fail "deploy/amc certs without DIR succeeded"
"$root/deploy/amc" certs "$tmp/x" --days 0 --bin-dir "$bin" >/dev/null 2>&1 && fail "deploy/amc certs --days 0 succeeded"

c="$tmp/c"
mkdir -p "$c"
# On loopback, a domain of its own: the documents name it (a system file of another domain is refused).
cat >"$tmp/system.toml" <<TOML
robot = "rezero"
[dds]
domain_id = 87
profiles_file = "$root/config/dds/profiles.xml"
[dds.security]
certs_dir = "$c"
TOML
certs "$c" --days 2 --config "$tmp/system.toml"
[ "$(mode "$c/ca")" = 700 ] || fail "ca/ is mode $(mode "$c/ca")"
for k in "$c"/ca/*.key; do [ "$(mode "$k")" = 600 ] || fail "$k is mode $(mode "$k")"; done
identities="$("$bin/amc-security" identities)"
[ "$(echo "$identities" | wc -l)" -eq 7 ] || fail "not 7 identities: $identities"
for id in $identities; do
  [ "$(mode "$c/$id/key.pem")" = 600 ] || fail "$id/key.pem is mode $(mode "$c/$id/key.pem")"
  subject="$(openssl x509 -in "$c/$id/cert.pem" -noout -subject -nameopt RFC2253 | sed 's/^subject=//')"
  [ "$subject" = "$("$bin/amc-security" subject "$id")" ] || fail "$id: certificate subject '$subject'"
  grep -qF "<subject_name>$subject</subject_name>" "$c/$id/permissions.xml" || fail "$id: permissions not for '$subject'"
  openssl verify -CAfile "$c/identity_ca.pem" "$c/$id/cert.pem" >/dev/null || fail "$id: certificate does not verify"
  openssl smime -verify -in "$c/$id/permissions.p7s" -CAfile "$c/permissions_ca.pem" -text 2>/dev/null |
    tr -d '\r' >"$tmp/content.xml" || fail "$id: permissions signature does not verify"
  diff -q "$tmp/content.xml" "$c/$id/permissions.xml" >/dev/null || fail "$id: signed permissions differ from permissions.xml"
  end="$(openssl x509 -in "$c/$id/cert.pem" -noout -enddate | sed 's/^notAfter=//')"
  left=$(( $(date -d "$end" +%s) - $(date +%s) ))
  [ "$left" -gt $((2 * 86400 - 600)) ] && [ "$left" -le $((2 * 86400 + 60)) ] || fail "$id: valid for $left s, not 2 days"
done
openssl smime -verify -in "$c/governance.p7s" -CAfile "$c/permissions_ca.pem" -text >/dev/null 2>&1 ||
  fail "governance signature does not verify"
grep -q "<allow_unauthenticated_participants>false</allow_unauthenticated_participants>" "$c/governance.xml" ||
  fail "the governance lets unauthenticated participants in"

# A second run keeps every key and issues new certificates; --rotate makes new keys.
sums() { sha256sum "$c"/ca/*.key "$c"/*/key.pem | awk '{print $1}'; }
before="$(sums)"
serial="$(openssl x509 -in "$c/mpc/cert.pem" -noout -serial)"
certs "$c" --config "$tmp/system.toml"
[ "$(sums)" = "$before" ] || fail "a second run changed keys"
[ "$(openssl x509 -in "$c/mpc/cert.pem" -noout -serial)" != "$serial" ] || fail "a second run kept the old certificate"
certs "$c" --rotate --config "$tmp/system.toml"
after="$(sums)"
[ "$(comm -12 <(echo "$before" | sort) <(echo "$after" | sort) | wc -l)" -eq 0 ] || fail "--rotate kept a key"
"$bin/amc-security" check --system "$tmp/system.toml" >/dev/null || fail "amc-security check after --rotate"

# Processes refused at start: the monitor (observer) and amc-ctl (operator).
"$bin/amc-monitor" list --wait 0.5 --system "$tmp/system.toml" >"$tmp/list.txt" 2>&1 || { cat "$tmp/list.txt" >&2; fail "amc-monitor list with good credentials"; }
chmod 644 "$c/observer/key.pem"
if "$bin/amc-monitor" list --wait 0.5 --system "$tmp/system.toml" >"$tmp/out.txt" 2>&1; then fail "a world-readable key was accepted"; fi
grep -qF "$c/observer/key.pem: private key accessible to group or others (mode 0644)" "$tmp/out.txt" ||
  { cat "$tmp/out.txt" >&2; fail "world-readable key: not the file and the reason"; }
chmod 600 "$c/observer/key.pem"
certs "$tmp/other" --config "$tmp/system.toml"
cp "$tmp/other/operator/cert.pem" "$tmp/other/operator/key.pem" "$c/operator/"
if "$bin/amc-ctl" --system "$tmp/system.toml" --timeout 1 mode lqr >"$tmp/out.txt" 2>&1; then fail "another CA's certificate was accepted"; fi
grep -qF "$c/operator/cert.pem: not issued by the identity CA $c/identity_ca.pem" "$tmp/out.txt" ||
  { cat "$tmp/out.txt" >&2; fail "another CA's certificate: not the file and the reason"; }
# The README's access table is the code's.
mapfile -t rows < <("$bin/amc-security" table | grep '^| `')
[ "${#rows[@]}" -ge 14 ] || fail "amc-security table printed ${#rows[@]} topics"
for row in "${rows[@]}"; do grep -qxF "$row" "$root/README.md" || fail "README.md lacks the access table's row: $row"; done
echo "deploy/amc certs: pass"
