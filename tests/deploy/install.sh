#!/usr/bin/env bash
# Installs what the deployment test needs (scripts/deps/deploy.txt, which `make deps` installs
# too, plus kubectl when none is present). No-op when present.
#   podman + runc: run OCI containers without a Docker engine; debootstrap: make the base image
#   locally (no registry is reachable); docker-compose: validate deploy/compose.yaml;
#   kubectl: render deploy/k8s with its built-in kustomize (offline, no cluster needed).
set -euo pipefail
mapfile -t wanted < <(sed -e 's/#.*//' -e 's/[[:space:]]//g' "$(dirname "$0")/../../scripts/deps/deploy.txt" | grep -v '^$')
# kubectl may already come from another package (it then owns /usr/bin/kubectl): keep that one.
command -v kubectl >/dev/null || wanted+=(kubernetes-client)
missing=()
for p in "${wanted[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0
echo "deploy-test: installing ${missing[*]}"
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
