#!/usr/bin/env bash
# make-pki.sh: the keys, certificates and signed documents of a secure privflock
# cluster (DDS Security 1.1 builtins: PKI-DH, Access-Permissions, AES-GCM-GMAC).
# deploy/README.md "A secure cluster" walks through using it.
#
#   make-pki.sh OUT_DIR [--coordinators N] [--workers M] [--monitors K] [options]
#
# Creates (ECDSA prime256v1 keys, SHA-256 signatures, OpenSSL):
#   OUT_DIR/ca/identity_ca.{pem,key}      the identity CA: signs every node's certificate
#   OUT_DIR/ca/permissions_ca.{pem,key}   the permissions CA, a separate key (Fast DDS 2.9.1 has
#                                         CVE-2023-24010: never let one CA do both jobs)
#   OUT_DIR/governance.xml                discovery, liveliness and RTPS messages encrypted,
#                                         every topic access-controlled, its data encrypted
#   OUT_DIR/nodes/NODE/                   what node NODE needs, and nothing more (copy this folder):
#       identity_ca.pem permissions_ca.pem governance.p7s   (public, the same on every node)
#       cert.pem                                            (the node's identity, subject
#                                                            CN=NODE,OU=ROLE,O=privflock)
#       key.pem                                             (SECRET: the node's private key, mode 0600)
#       permissions.xml permissions.p7s                     (what the node may publish and read, signed)
# Nodes are named coordinator-1..N, worker-1..M, monitor-1..K. Roles (enforced by the
# permissions documents, so by every participant, not by privflock's own code):
#   coordinator  publishes privflock/tasks, privflock/progress; reads privflock/results, privflock/workers
#   worker       reads privflock/tasks; publishes privflock/results, privflock/workers
#   monitor      reads privflock/progress, privflock/workers; publishes nothing
# Anything else is denied.
#
# Idempotent: existing CAs, keys and certificates are kept (a second run only adds the
# nodes that are missing and re-signs the documents). It never replaces a CA without --force.
#
# Options:
#   --coordinators N   coordinator nodes (default 1)
#   --workers M        worker nodes (default 0)
#   --monitors K       monitor nodes (default 0)
#   --days D           validity of new node certificates and permissions, in days (default 365)
#   --ca-days D        validity of new CAs, in days (default 3650)
#   --not-before T     new node certificates and permissions valid from T (UTC, YYYYmmddHHMMSS;
#                      default now), e.g. to stage a rotation
#   --not-after T      ... until T (UTC, YYYYmmddHHMMSS; default now + --days)
#   --domains A-B      DDS domain ids the documents cover (default 0-232)
#   --data-protection K  ENCRYPT (default), SIGN or NONE: the governance's per-sample protection of
#                      topic data, on top of the RTPS message encryption that always applies
#   --rotate NODE      give NODE a new key and certificate (its old certificate stays valid until it
#                      expires: revoke it as well to shut the old one out)
#   --revoke NODE      shut NODE out: a new permissions CA, governance and permissions re-signed for
#                      every other node, NODE's folder removed, NODE listed in ca/revoked.txt (never
#                      made again under that name). Copy permissions_ca.pem, governance.p7s and
#                      permissions.p7s to every remaining node and restart them.
#   --force            replace the CAs (and so every certificate and document) even if they exist
#   -h, --help         this text
# Exit status: 0 done, 2 usage error, 1 an OpenSSL step failed.
set -euo pipefail

usage() { sed -n '2,/^set -euo/p' "$0" | sed '$d' | sed 's/^# \{0,1\}//'; }
die() { echo "make-pki: $*" >&2; exit 2; }

out=""; n_coord=1; n_work=0; n_mon=0; days=365; ca_days=3650; not_before=""; not_after=""
dom_min=0; dom_max=232; force=0; rotate=(); revoke=(); data_protection=ENCRYPT
int_arg() { [[ "$2" =~ ^[0-9]+$ ]] || die "$1 needs a non-negative integer, got '${2:-}'"; }
time_arg() { [[ "$2" =~ ^[0-9]{14}$ ]] || die "$1 needs a UTC time YYYYmmddHHMMSS, got '${2:-}'"; }
while [ $# -gt 0 ]; do
  case "$1" in
    -h|--help) usage; exit 0 ;;
    --coordinators) int_arg "$1" "${2:-}"; n_coord="$2"; shift 2 ;;
    --workers) int_arg "$1" "${2:-}"; n_work="$2"; shift 2 ;;
    --monitors) int_arg "$1" "${2:-}"; n_mon="$2"; shift 2 ;;
    --days) int_arg "$1" "${2:-}"; [ "$2" -ge 1 ] || die "--days must be >= 1"; days="$2"; shift 2 ;;
    --ca-days) int_arg "$1" "${2:-}"; [ "$2" -ge 1 ] || die "--ca-days must be >= 1"; ca_days="$2"; shift 2 ;;
    --not-before) time_arg "$1" "${2:-}"; not_before="$2"; shift 2 ;;
    --not-after) time_arg "$1" "${2:-}"; not_after="$2"; shift 2 ;;
    --domains) [[ "${2:-}" =~ ^([0-9]+)-([0-9]+)$ ]] || die "--domains needs A-B, got '${2:-}'"
               dom_min="${BASH_REMATCH[1]}"; dom_max="${BASH_REMATCH[2]}"
               [ "$dom_min" -le "$dom_max" ] && [ "$dom_max" -le 232 ] || die "--domains must be within 0-232, got '$2'"
               shift 2 ;;
    --data-protection) case "${2:-}" in ENCRYPT|SIGN|NONE) data_protection="$2" ;;
                         *) die "--data-protection must be ENCRYPT, SIGN or NONE, got '${2:-}'" ;; esac; shift 2 ;;
    --rotate) [ -n "${2:-}" ] || die "--rotate needs a node name"; rotate+=("$2"); shift 2 ;;
    --revoke) [ -n "${2:-}" ] || die "--revoke needs a node name"; revoke+=("$2"); shift 2 ;;
    --force) force=1; shift ;;
    -*) die "unknown option '$1' (see --help)" ;;
    *) [ -z "$out" ] || die "one OUT_DIR only (got '$out' and '$1')"; out="$1"; shift ;;
  esac
done
[ -n "$out" ] || { usage >&2; exit 2; }
command -v openssl >/dev/null || { echo "make-pki: openssl not found (apt-get install openssl)" >&2; exit 1; }
[ $((n_coord + n_work + n_mon)) -ge 1 ] || [ ${#revoke[@]} -gt 0 ] || [ ${#rotate[@]} -gt 0 ] || die "no nodes asked for"

umask 077
mkdir -p "$out/ca" "$out/nodes"
out="$(cd "$out" && pwd)"
ca="$out/ca"
now="$(date -u +%Y%m%d%H%M%S)"
[ -n "$not_before" ] || not_before="$now"
[ -n "$not_after" ] || not_after="$(date -u -d "@$(( $(date -u +%s) + days * 86400 ))" +%Y%m%d%H%M%S)"
[ "$not_before" \< "$not_after" ] || die "--not-before $not_before is not before --not-after $not_after"
iso() { echo "${1:0:4}-${1:4:2}-${1:6:2}T${1:8:2}:${1:10:2}:${1:12:2}"; }

newkey() { openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:prime256v1 -pkeyopt ec_param_enc:named_curve -out "$1" 2>/dev/null; chmod 600 "$1"; }

# A CA: a self-signed certificate with its own `openssl ca` database (serials, index).
make_ca() {  # make_ca NAME CN
  local name="$1" cn="$2"
  rm -rf "$ca/$name-db"; mkdir -p "$ca/$name-db/issued"
  : > "$ca/$name-db/index.txt"; openssl rand -hex 16 > "$ca/$name-db/serial"
  newkey "$ca/$name.key"
  openssl req -x509 -new -sha256 -key "$ca/$name.key" -days "$ca_days" -subj "/O=privflock/CN=$cn" \
    -addext "basicConstraints=critical,CA:TRUE" -addext "keyUsage=critical,keyCertSign,cRLSign,digitalSignature" \
    -out "$ca/$name.pem"
  chmod 644 "$ca/$name.pem"
  cat > "$ca/$name-db/openssl.cnf" <<CNF
[ ca ]
default_ca = this_ca
[ this_ca ]
database = $ca/$name-db/index.txt
new_certs_dir = $ca/$name-db/issued
serial = $ca/$name-db/serial
certificate = $ca/$name.pem
private_key = $ca/$name.key
default_md = sha256
policy = any_name
unique_subject = no
copy_extensions = none
x509_extensions = node_ext
[ any_name ]
organizationName = supplied
organizationalUnitName = supplied
commonName = supplied
[ node_ext ]
basicConstraints = critical,CA:FALSE
keyUsage = critical,digitalSignature,keyAgreement
CNF
}

if [ "$force" = 1 ] || [ ! -f "$ca/identity_ca.pem" ] || [ ! -f "$ca/identity_ca.key" ]; then
  [ "$force" = 1 ] || [ ! -f "$ca/identity_ca.pem" ] || die "$ca/identity_ca.key is missing; use --force to make new CAs"
  make_ca identity_ca "privflock identity CA"
  rm -rf "$out/nodes"/* "$ca/revoked.txt"  # every node certificate was signed by the old CA
  echo "make-pki: new identity CA $ca/identity_ca.pem"
fi
if [ "$force" = 1 ] || [ ! -f "$ca/permissions_ca.pem" ] || [ ! -f "$ca/permissions_ca.key" ]; then
  [ "$force" = 1 ] || [ ! -f "$ca/permissions_ca.pem" ] || die "$ca/permissions_ca.key is missing; use --force to make new CAs"
  make_ca permissions_ca "privflock permissions CA"
  echo "make-pki: new permissions CA $ca/permissions_ca.pem"
fi

# Revocation: a new permissions CA; the revoked nodes' signed permissions no longer verify anywhere.
for node in "${revoke[@]}"; do
  [ -d "$out/nodes/$node" ] || die "--revoke $node: no such node in $out/nodes"
  rm -rf "$out/nodes/$node"
  echo "$node" >> "$ca/revoked.txt"
  echo "make-pki: revoked $node (listed in $ca/revoked.txt: never re-created under that name)"
done
if [ ${#revoke[@]} -gt 0 ]; then
  make_ca permissions_ca "privflock permissions CA"
  echo "make-pki: new permissions CA $ca/permissions_ca.pem: copy permissions_ca.pem, governance.p7s and permissions.p7s to every node"
fi

smime_sign() {  # smime_sign IN.xml OUT.p7s
  openssl smime -sign -text -in "$1" -out "$2" -signer "$ca/permissions_ca.pem" -inkey "$ca/permissions_ca.key"
  chmod 644 "$2"
}

cat > "$out/governance.xml" <<XML
<?xml version="1.0" encoding="UTF-8"?>
<!-- privflock governance (deploy/security/make-pki.sh): strangers cannot join, nothing travels in clear. -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>$dom_min</min><max>$dom_max</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>ENCRYPT</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>NONE</metadata_protection_kind>
          <data_protection_kind>$data_protection</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
XML
chmod 644 "$out/governance.xml"
smime_sign "$out/governance.xml" "$out/governance.p7s"

topics_xml() { local t; echo -n "<topics>"; for t in "$@"; do echo -n "<topic>privflock/$t</topic>"; done; echo -n "</topics>"; }

permissions_for() {  # permissions_for NODE ROLE SUBJECT
  local node="$1" role="$2" subject="$3" pub sub
  case "$role" in
    coordinator) pub="$(topics_xml tasks progress)"; sub="$(topics_xml results workers)" ;;
    worker) pub="$(topics_xml results workers)"; sub="$(topics_xml tasks)" ;;
    monitor) pub=""; sub="$(topics_xml progress workers)" ;;
  esac
  local dir="$out/nodes/$node"
  local vfrom vuntil
  vfrom="$(openssl x509 -in "$dir/cert.pem" -noout -startdate | cut -d= -f2)"
  vuntil="$(openssl x509 -in "$dir/cert.pem" -noout -enddate | cut -d= -f2)"
  vfrom="$(date -u -d "$vfrom" +%Y-%m-%dT%H:%M:%S)"; vuntil="$(date -u -d "$vuntil" +%Y-%m-%dT%H:%M:%S)"
  {
    echo '<?xml version="1.0" encoding="UTF-8"?>'
    echo "<!-- privflock permissions of $node (role $role), deploy/security/make-pki.sh -->"
    echo '<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"'
    echo '     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">'
    echo '  <permissions>'
    echo "    <grant name=\"$node\">"
    echo "      <subject_name>$subject</subject_name>"
    echo "      <validity><not_before>$vfrom</not_before><not_after>$vuntil</not_after></validity>"
    echo '      <allow_rule>'
    echo "        <domains><id_range><min>$dom_min</min><max>$dom_max</max></id_range></domains>"
    [ -n "$pub" ] && echo "        <publish>$pub</publish>"
    echo "        <subscribe>$sub</subscribe>"
    echo '      </allow_rule>'
    echo '      <default>DENY</default>'
    echo '    </grant>'
    echo '  </permissions>'
    echo '</dds>'
  } > "$dir/permissions.xml"
  chmod 644 "$dir/permissions.xml"
  smime_sign "$dir/permissions.xml" "$dir/permissions.p7s"
}

node_cert() {  # node_cert NODE ROLE: a new key and certificate
  local node="$1" role="$2" dir="$out/nodes/$1"
  mkdir -p "$dir"
  newkey "$dir/key.pem.new"
  openssl req -new -sha256 -key "$dir/key.pem.new" -subj "/O=privflock/OU=$role/CN=$node" -out "$dir/cert.csr"
  openssl ca -batch -notext -preserveDN -config "$ca/identity_ca-db/openssl.cnf" \
    -startdate "${not_before:2}Z" -enddate "${not_after:2}Z" -in "$dir/cert.csr" -out "$dir/cert.pem.new" 2>/dev/null ||
    { echo "make-pki: openssl ca failed for $node" >&2; exit 1; }
  rm -f "$dir/cert.csr"
  mv "$dir/key.pem.new" "$dir/key.pem"; mv "$dir/cert.pem.new" "$dir/cert.pem"
  chmod 600 "$dir/key.pem"; chmod 644 "$dir/cert.pem"
  echo "make-pki: $node: new certificate $(openssl x509 -in "$dir/cert.pem" -noout -subject -nameopt RFC2253 | sed 's/^subject=//')"
}

node_role() { case "$1" in coordinator-*) echo coordinator ;; worker-*) echo worker ;; monitor-*) echo monitor ;; *) echo "" ;; esac; }

wanted=()
for i in $(seq 1 "$n_coord"); do wanted+=("coordinator-$i"); done
for i in $(seq 1 "$n_work"); do wanted+=("worker-$i"); done
for i in $(seq 1 "$n_mon"); do wanted+=("monitor-$i"); done
for node in "${rotate[@]}"; do
  [ -d "$out/nodes/$node" ] || die "--rotate $node: no such node in $out/nodes"
done
is_revoked() {
  local r; for r in "${revoke[@]}"; do [ "$r" = "$1" ] && return 0; done
  [ -f "$ca/revoked.txt" ] && grep -qxF "$1" "$ca/revoked.txt"
}

# Every node folder there is (old ones included), plus the ones asked for.
all=("${wanted[@]}")
for d in "$out/nodes"/*/; do [ -d "$d" ] && all+=("$(basename "$d")"); done
mapfile -t all < <(printf '%s\n' "${all[@]}" | sort -u -V)
for node in "${all[@]}"; do
  [ -n "$node" ] || continue
  if is_revoked "$node"; then
    for r in "${wanted[@]}"; do [ "$r" = "$node" ] && echo "make-pki: $node was revoked ($ca/revoked.txt): not re-created" >&2; done
    continue
  fi
  role="$(node_role "$node")"
  [ -n "$role" ] || { echo "make-pki: skipping $out/nodes/$node (not coordinator-N, worker-N or monitor-N)" >&2; continue; }
  dir="$out/nodes/$node"
  rot=0; for r in "${rotate[@]}"; do [ "$r" = "$node" ] && rot=1; done
  if [ "$rot" = 1 ] || [ ! -f "$dir/cert.pem" ] || [ ! -f "$dir/key.pem" ] ||
     ! openssl verify -CAfile "$ca/identity_ca.pem" "$dir/cert.pem" >/dev/null 2>&1; then
    node_cert "$node" "$role"
  fi
  subject="$(openssl x509 -in "$dir/cert.pem" -noout -subject -nameopt RFC2253 | sed 's/^subject=//')"
  permissions_for "$node" "$role" "$subject"
  cp "$ca/identity_ca.pem" "$ca/permissions_ca.pem" "$out/governance.p7s" "$dir/"
  chmod 644 "$dir/identity_ca.pem" "$dir/permissions_ca.pem" "$dir/governance.p7s"
done
echo "make-pki: $out/nodes: $(ls "$out/nodes" | tr '\n' ' ')"
