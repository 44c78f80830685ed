#!/bin/sh
# The layers' arrows run one way: apps -> runtime -> sim -> lib. Fails naming every include against
# them, and if handarm-kin (a core tool: model, ik, robot description) links ODE or LCM.
#   tools/check_layers.sh SOURCE_DIR HANDARM_KIN
set -u
source_dir=$1
kin=$2
status=0
against() {  # FOLDER PATTERN WHAT
  found=$(grep -rnE "#include \"($2)" "$source_dir/$1")
  if [ -n "$found" ]; then
    echo "$1/ includes $3:"
    echo "$found"
    status=1
  fi
}
against lib 'handarm/sim/|handarm/node/|handarm/runtime/|handarm/config/scenario' 'sim/ or runtime/'
against sim 'handarm/node/|handarm/runtime/|handarm/config/scenario' 'runtime/'
against runtime 'handarm-|common/' 'apps/'
if ! libraries=$(ldd "$kin"); then
  echo "ldd $kin failed"
  exit 1
fi
# libode/liblcm: a bare 'ode' would match liburdfdom_model.
linked=$(echo "$libraries" | grep -E 'libode|liblcm')
if [ -n "$linked" ]; then
  echo "$kin links ODE or LCM:"
  echo "$linked"
  status=1
fi
[ $status -eq 0 ] && echo "layers ok: lib/ and sim/ include no layer above them; $kin links no ODE and no LCM"
exit $status
