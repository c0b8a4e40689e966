#!/usr/bin/env bash
# A small private PKI for tseasl with openssl: a CA, a server certificate and client
# certificates. For a lab, a test or a first deployment; a fleet with its own CA signs the same
# kinds of certificates (see the README's "TLS and identities").
#
#   scripts/make-pki.sh OUT_DIR [--server-name NAME]... [--client IDENTITY[=URI]]...
#
#   --server-name NAME   a DNS name or IP address of the server (default: localhost, 127.0.0.1)
#   --client ID          a client certificate with CN=ID
#   --client ID=URI      ... and the URI SAN URI (the server takes the URI SAN as the identity)
#
# Writes OUT_DIR/ca.pem, ca.key, server.pem, server.key and <ID>.pem, <ID>.key per client.
# Keys are EC P-256, unencrypted, readable by the owner only. Certificates last 825 days.
set -euo pipefail
[ $# -ge 1 ] || { sed -n 2,13p "$0"; exit 2; }
out=$1
shift
names=()
clients=()
while [ $# -gt 0 ]; do
  case "$1" in
    --server-name) names+=("$2"); shift 2 ;;
    --client) clients+=("$2"); shift 2 ;;
    *) echo "make-pki.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
[ ${#names[@]} -gt 0 ] || names=(localhost 127.0.0.1)
command -v openssl >/dev/null || { echo "make-pki.sh: needs openssl (apt-get install openssl)" >&2; exit 2; }
mkdir -p "$out"
umask 077
days=825

key() { openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:P-256 -out "$1" 2>/dev/null; }

# The CA.
if [ ! -f "$out/ca.pem" ]; then
  key "$out/ca.key"
  openssl req -x509 -new -key "$out/ca.key" -sha256 -days "$days" -subj "/CN=tseasl CA" \
    -addext "basicConstraints=critical,CA:TRUE" -addext "keyUsage=critical,keyCertSign,cRLSign" \
    -out "$out/ca.pem"
fi

# sign NAME CN EXTENSIONS: NAME.key and NAME.pem signed by the CA.
sign() {
  local name=$1 cn=$2 ext=$3
  key "$out/$name.key"
  openssl req -new -key "$out/$name.key" -subj "/CN=$cn" -out "$out/$name.csr"
  printf '%s\n' "$ext" >"$out/$name.ext"
  openssl x509 -req -in "$out/$name.csr" -CA "$out/ca.pem" -CAkey "$out/ca.key" -CAcreateserial \
    -days "$days" -sha256 -extfile "$out/$name.ext" -out "$out/$name.pem" 2>/dev/null
  rm -f "$out/$name.csr" "$out/$name.ext"
}

san=""
for n in "${names[@]}"; do
  if [[ "$n" =~ ^[0-9.]+$ || "$n" == *:* ]]; then san+="${san:+,}IP:$n"; else san+="${san:+,}DNS:$n"; fi
done
sign server "${names[0]}" "basicConstraints=CA:FALSE
keyUsage=critical,digitalSignature,keyEncipherment
extendedKeyUsage=serverAuth
subjectAltName=$san"

for c in ${clients[@]+"${clients[@]}"}; do
  id=${c%%=*}
  ext="basicConstraints=CA:FALSE
keyUsage=critical,digitalSignature,keyEncipherment
extendedKeyUsage=clientAuth"
  [[ "$c" == *=* ]] && ext+="
subjectAltName=URI:${c#*=}"
  sign "$id" "$id" "$ext"
done
rm -f "$out/ca.srl"
chmod 0644 "$out"/*.pem
echo "make-pki.sh: wrote $(ls "$out" | tr '\n' ' ')in $out"
