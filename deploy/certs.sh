# DDS Security credentials for AMC, made with openssl (sourced by deploy/amc):
#   make_certs DIR SYSTEM.toml DAYS ROTATE BIN_DIR
# DIR gets
#   identity_ca.pem, permissions_ca.pem   the two CAs' certificates (self-signed)
#   ca/identity_ca.key, ca/permissions_ca.key
#                                         their private keys: keep them on the machine that signs
#   governance.xml, governance.p7s        what is protected, and how; signed by the permissions CA
#   IDENTITY/key.pem                      each identity's private key (mode 0600)
#   IDENTITY/cert.pem                     its certificate, issued by the identity CA
#   IDENTITY/permissions.xml, .p7s        what it may write and read; signed by the permissions CA
# for every identity amc-security knows (the components, operator, observer).
# Keys are P-256 (ECDSA), certificates and grants valid for DAYS days from now.
# Existing keys are kept unless ROTATE is 1; certificates and documents are
# made again on every run (the documents from the topic table of this build).

make_certs() {
  local dir="$1" system="$2" days="$3" rotate="$4" bin="$5"
  local security="$bin/amc-security"
  [ -x "$security" ] || { say "certs: $security missing (deploy/amc build)"; return 1; }
  command -v openssl >/dev/null || { say "certs: openssl missing (deploy/amc setup)"; return 1; }
  (
    set -euo pipefail
    umask 077  # keys 0600 and folders 0700 from the start, never briefly readable
    mkdir -p "$dir/ca"
    cd "$dir"
    dir="$(pwd)"
    local start end
    # The grants' dates as Fast DDS reads them (local time), the certificates' as openssl makes them.
    start="$(date +%Y-%m-%dT%H:%M:%S)"
    end="$(date -d "+$days days" +%Y-%m-%dT%H:%M:%S)"
    new_key() {  # FILE
      if [ "$rotate" = 1 ] || [ ! -s "$1" ]; then
        openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:P-256 -out "$1.new"
        mv -f "$1.new" "$1"
        echo new
      else
        chmod 600 "$1"
        echo kept
      fi
    }
    local kind state
    for kind in identity permissions; do
      state="$(new_key "ca/${kind}_ca.key")"
      if [ "$state" = new ] || [ ! -s "${kind}_ca.pem" ]; then
        openssl req -x509 -new -key "ca/${kind}_ca.key" -subj "/O=AMC/CN=AMC $kind CA" -days "$days" -sha256 \
          -addext "basicConstraints=critical,CA:TRUE" -addext "keyUsage=critical,keyCertSign,cRLSign,digitalSignature" \
          -out "${kind}_ca.pem.new"
        mv -f "${kind}_ca.pem.new" "${kind}_ca.pem"
      fi
      chmod 644 "${kind}_ca.pem"
    done
    local extensions
    extensions="$(mktemp)"
    trap 'rm -f "$extensions" "$extensions.log"' EXIT
    printf 'basicConstraints=critical,CA:FALSE\nkeyUsage=critical,digitalSignature,keyAgreement\n' >"$extensions"
    sign() {  # IN OUT: S/MIME, the text inside the signature (base64), as Fast DDS reads it
      openssl smime -sign -text -nodetach -in "$1" -signer permissions_ca.pem -inkey ca/permissions_ca.key \
        -out "$2.new"
      chmod 644 "$2.new"
      mv -f "$2.new" "$2"
    }
    "$security" governance --system "$system" >governance.xml
    chmod 644 governance.xml
    sign governance.xml governance.p7s
    local identity keys=()
    for identity in $("$security" identities); do
      mkdir -p "$identity"
      chmod 755 "$identity"
      keys+=("$identity: $(new_key "$identity/key.pem")")
      openssl req -new -key "$identity/key.pem" -subj "$("$security" subject "$identity" --openssl)" |
        openssl x509 -req -CA identity_ca.pem -CAkey ca/identity_ca.key -set_serial "0x$(openssl rand -hex 16)" \
          -days "$days" -sha256 -extfile "$extensions" -out "$identity/cert.pem.new" 2>"$extensions.log" ||
        { cat "$extensions.log" >&2; exit 1; }
      chmod 644 "$identity/cert.pem.new"
      mv -f "$identity/cert.pem.new" "$identity/cert.pem"
      "$security" permissions "$identity" --system "$system" --not-before "$start" --not-after "$end" \
        >"$identity/permissions.xml"
      chmod 644 "$identity/permissions.xml"
      sign "$identity/permissions.xml" "$identity/permissions.p7s"
    done
    chmod 755 .
    say "certs: $dir: keys ${keys[*]}; certificates and documents valid until $end"
    "$security" check --system "$system" --certs "$dir" >/dev/null
  )
}
