#!/usr/bin/env bash
# DDS-Security material for mrtmp (Fast DDS's built-in PKI-DH, Access-Permissions and
# AES-GCM-GMAC plugins), made with openssl:
#
#   make-security.sh [--robots r1,r2,...] DIR    make or complete DIR
#   make-security.sh --check DIR                 verify DIR the way Fast DDS will
#
# DIR gets an identity CA and a permissions CA (identity_ca.pem, permissions_ca.pem; their
# keys in DIR/ca/), governance.p7s (governance.xml beside this script, signed), and for
# each identity a key, a certificate and signed permissions (<id>.key, <id>.pem,
# permissions_<id>.p7s). The identities and what each may publish (idl/topics.idl):
#   world       the world topics, mrtmp/robot/state and mrtmp/exec/result, in partition "world"
#   allocator   mrtmp/alloc/{announce,assignment,target_reply}, mrtmp/run/status, in "allocator"
#   tool        mrtmp/alloc/target_request (mrtmp add-targets), in "add-targets"
#   observer    nothing (tests and monitors)
#   agent-<r>   mrtmp/exec/command, mrtmp/agent/status, mrtmp/alloc/{bid,ack},
#               mrtmp/task/progress, mrtmp/motion/reservation and mrtmp/motion/grant, in
#               partition "<r>" only
# Every identity may subscribe to every mrtmp topic. An existing CA and existing identities
# are kept, and a document is signed again only when its text changed; run it again with
# more robots to add their agents. DIR holds every key: it is for the machine that makes
# the material. Give each machine only the public part and its own identity (see
# docs/dds.md, "DDS-Security"). Exit 2 on bad usage, 1 when openssl fails (its message is
# shown) or --check finds a problem.
set -euo pipefail
umask 077  # keys, and everything beside them, readable by this user only

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
usage() { sed -n '2,22p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; }

dir="" check=0 robots=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --robots)
      [[ $# -ge 2 ]] || { echo "make-security.sh: --robots needs a value" >&2; exit 2; }
      IFS=, read -ra robots <<<"$2"
      shift 2 ;;
    --check) check=1; shift ;;
    -h | --help) usage; exit 0 ;;
    -*) echo "make-security.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
    *)
      [[ -z "$dir" ]] || { echo "make-security.sh: one directory only ('$dir', '$1')" >&2; exit 2; }
      dir="$1"; shift ;;
  esac
done
[[ -n "$dir" ]] || { usage >&2; exit 2; }
for r in "${robots[@]}"; do
  # A robot id names a DDS partition and a certificate subject: no patterns, no separators.
  [[ "$r" =~ ^[A-Za-z0-9_.-]+$ ]] || {
    echo "make-security.sh: --robots: '$r' is not a robot id (letters, digits, '_', '-', '.')" >&2
    exit 2
  }
done

check_dir() {
  local bad=0 f id
  for f in identity_ca.pem permissions_ca.pem governance.p7s; do
    [[ -r "$dir/$f" ]] || { echo "$dir/$f: missing" >&2; bad=1; }
  done
  [[ $bad == 0 ]] || return 1
  openssl smime -verify -text -CAfile "$dir/permissions_ca.pem" -in "$dir/governance.p7s" \
    -out /dev/null 2>/dev/null || { echo "$dir/governance.p7s: not signed by permissions_ca.pem" >&2; bad=1; }
  for f in "$dir"/*.pem; do
    id="$(basename "$f" .pem)"
    [[ "$id" == identity_ca || "$id" == permissions_ca ]] && continue
    openssl verify -CAfile "$dir/identity_ca.pem" "$f" >/dev/null 2>&1 ||
      { echo "$f: not a valid certificate of identity_ca.pem ($(openssl verify -CAfile "$dir/identity_ca.pem" "$f" 2>&1 | tail -1))" >&2; bad=1; }
    [[ -r "$dir/$id.key" ]] || { echo "$dir/$id.key: missing" >&2; bad=1; }
    if ! openssl smime -verify -text -CAfile "$dir/permissions_ca.pem" \
      -in "$dir/permissions_$id.p7s" -out /dev/null 2>/dev/null; then
      echo "$dir/permissions_$id.p7s: missing or not signed by permissions_ca.pem" >&2; bad=1
    elif ! openssl smime -verify -text -CAfile "$dir/permissions_ca.pem" \
      -in "$dir/permissions_$id.p7s" -out - 2>/dev/null |
      grep -qF "<subject_name>$(subject "$f")</subject_name>"; then
      echo "$dir/permissions_$id.p7s: its subject_name is not $(subject "$f")" >&2; bad=1
    fi
  done
  return $bad
}

subject() { openssl x509 -in "$1" -noout -subject -nameopt RFC2253 | sed 's/^subject=//'; }

# Runs an openssl command quietly; on failure shows what it said and exits 1.
quiet() {
  local log
  log="$(mktemp)"
  if ! "$@" >"$log" 2>&1; then
    echo "make-security.sh: failed: $*" >&2
    cat "$log" >&2
    rm -f "$log"
    exit 1
  fi
  rm -f "$log"
}

if [[ $check == 1 ]]; then
  check_dir && echo "$dir: every certificate and signed document checks out"
  exit $?
fi

command -v openssl >/dev/null || { echo "make-security.sh: openssl not found (apt-get install openssl)" >&2; exit 1; }
mkdir -p "$dir/ca"
chmod 700 "$dir/ca"
# Backdated a day, so that a node whose clock is a little behind accepts them.
start="$(date -u -d '1 day ago' +%Y%m%d%H%M%SZ)"
end="$(date -u -d '10 years' +%Y%m%d%H%M%SZ)"
default_grant_start="$(date -u -d '2 days ago' +%Y-%m-%dT%H:%M:%S)"
default_grant_end="$(date -u -d '10 years' +%Y-%m-%dT%H:%M:%S)"
grant_start="$default_grant_start" grant_end="$default_grant_end"

# One openssl ca configuration per CA (its own index and serial).
ca_config() {
  local name="$1" d="$dir/ca/$1"
  mkdir -p "$d/certs"
  [[ -f "$d/index.txt" ]] || : >"$d/index.txt"
  [[ -f "$d/serial" ]] || echo 1000 >"$d/serial"
  cat >"$d/openssl.cnf" <<EOF
[ ca ]
default_ca = this_ca
[ this_ca ]
dir = $d
database = \$dir/index.txt
new_certs_dir = \$dir/certs
serial = \$dir/serial
default_md = sha256
policy = any
unique_subject = no
[ any ]
commonName = supplied
organizationName = optional
[ ca_ext ]
basicConstraints = critical, CA:TRUE
# The permissions CA signs the governance and permissions documents itself (S/MIME), so
# it needs digitalSignature besides keyCertSign.
keyUsage = critical, keyCertSign, cRLSign, digitalSignature
subjectKeyIdentifier = hash
[ leaf_ext ]
basicConstraints = CA:FALSE
keyUsage = critical, digitalSignature, keyAgreement
EOF
  echo "$d/openssl.cnf"
}

new_key_and_csr() {  # key csr common-name
  quiet openssl req -new -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes -keyout "$1" \
    -out "$2" -subj "/O=mrtmp/CN=$3"
}

make_ca() {  # name (identity or permissions)
  local name="$1" cnf
  cnf="$(ca_config "$name")"
  [[ -f "$dir/${name}_ca.pem" ]] && return 0
  new_key_and_csr "$dir/ca/${name}_ca.key" "$dir/ca/$name/ca.csr" "mrtmp $name CA"
  quiet openssl ca -batch -notext -selfsign -config "$cnf" -keyfile "$dir/ca/${name}_ca.key" \
    -in "$dir/ca/$name/ca.csr" -out "$dir/${name}_ca.pem" -startdate "$start" -enddate "$end" \
    -extensions ca_ext
}

sign() {  # in out: S/MIME, clear text (-text is what Fast DDS verifies against)
  [[ -f "$2" && ! "$1" -nt "$2" ]] && return 0  # signed already, and unchanged since
  [[ -r "$dir/ca/permissions_ca.key" ]] || {
    echo "make-security.sh: $2 needs signing, but $dir/ca/permissions_ca.key is not here" >&2
    exit 1
  }
  quiet openssl smime -sign -text -in "$1" -out "$2" -signer "$dir/permissions_ca.pem" \
    -inkey "$dir/ca/permissions_ca.key"
}

# new doc p7s: `new` replaces `doc` when its text differs (the old signature goes with
# it); then `doc` is signed into `p7s` unless signed already.
install_signed() {
  if [[ -f "$2" ]] && cmp -s "$1" "$2"; then
    rm "$1"
  else
    mv "$1" "$2"
    rm -f "$3"
  fi
  sign "$2" "$3"
}

topics_xml() {
  local t
  for t in "$@"; do printf '            <topic>%s</topic>\n' "$t"; done
}

# identity partition topic... (no topics: may only subscribe)
make_identity() {
  local id="$1" partition="$2"
  shift 2
  if [[ ! -f "$dir/$id.pem" ]]; then
    [[ -r "$dir/ca/identity_ca.key" ]] || {
      echo "make-security.sh: identity $id is new, but $dir/ca/identity_ca.key is not here" >&2
      exit 1
    }
    new_key_and_csr "$dir/$id.key" "$dir/ca/identity/$id.csr" "$id"
    quiet openssl ca -batch -notext -config "$dir/ca/identity/openssl.cnf" \
      -cert "$dir/identity_ca.pem" -keyfile "$dir/ca/identity_ca.key" \
      -in "$dir/ca/identity/$id.csr" -out "$dir/$id.pem" -startdate "$start" -enddate "$end" \
      -extensions leaf_ext
  fi
  local publish=""
  if [[ $# -gt 0 ]]; then
    publish="        <publish>
          <topics>
$(topics_xml "$@")
          </topics>
          <partitions><partition>$partition</partition></partitions>
        </publish>
"
  fi
  local xml="$dir/permissions_$id.xml"
  # A grant keeps the dates it was first made with: unchanged, it keeps its signature.
  if [[ -f "$xml" ]]; then
    grant_start="$(sed -n 's:.*<not_before>\(.*\)</not_before>.*:\1:p' "$xml")"
    grant_end="$(sed -n 's:.*<not_after>\(.*\)</not_after>.*:\1:p' "$xml")"
  fi
  cat >"$xml.new" <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="$id">
      <subject_name>$(subject "$dir/$id.pem")</subject_name>
      <validity>
        <not_before>$grant_start</not_before>
        <not_after>$grant_end</not_after>
      </validity>
      <allow_rule>
        <domains><id_range><min>0</min><max>232</max></id_range></domains>
${publish}        <subscribe>
          <topics><topic>mrtmp/*</topic></topics>
          <partitions><partition>*</partition></partitions>
        </subscribe>
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
EOF
  install_signed "$xml.new" "$xml" "$dir/permissions_$id.p7s"
  grant_start="$default_grant_start" grant_end="$default_grant_end"
}

make_ca identity
make_ca permissions
# The governance in force is kept beside its signature, signed again when it changes.
cp "$here/governance.xml" "$dir/governance.xml.new"
install_signed "$dir/governance.xml.new" "$dir/governance.xml" "$dir/governance.p7s"
make_identity world world mrtmp/world/scene mrtmp/world/object mrtmp/world/status \
  mrtmp/world/contact mrtmp/robot/state mrtmp/exec/result
make_identity allocator allocator mrtmp/alloc/announce mrtmp/alloc/assignment \
  mrtmp/alloc/target_reply mrtmp/run/status
make_identity tool add-targets mrtmp/alloc/target_request
make_identity observer observer
for r in "${robots[@]}"; do
  make_identity "agent-$r" "$r" mrtmp/exec/command mrtmp/agent/status mrtmp/alloc/bid \
    mrtmp/alloc/ack mrtmp/task/progress mrtmp/motion/reservation mrtmp/motion/grant
done
check_dir
echo "$dir: security material for world, allocator, tool, observer${robots[*]:+ and agents ${robots[*]}}"
