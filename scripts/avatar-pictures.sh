#!/usr/bin/env bash
# The strips of docs/avatar.md (docs/img/avatars/): each bundled and test avatar signing the first
# sentence of the cocktail story (the sample corpus) and the default avatar fingerspelling
# #BONJOUR (the real signers' lexicon), rendered by signcom-player with its default framing.
# Usage: scripts/avatar-pictures.sh BUILD_DIR [OUT_DIR]   (after `make test` or `make demo`)
set -euo pipefail
build=${1:?usage: scripts/avatar-pictures.sh BUILD_DIR [OUT_DIR]}
out=${2:-docs/img/avatars}
cd "$(dirname "$0")/.."
work=build/avatar-pictures
mkdir -p "$work" "$out"
dbtool=$build/dbtool/tool/signcom-dbtool
player=$build/player/app/signcom-player
"$dbtool" pack assets/corpus/corpus.toml -o "$work/sample.scpk" >/dev/null
"$dbtool" pack assets/lexicon/lexicon.toml -o "$work/lexicon.scpk" >/dev/null
story1=$(sed -e 's/#.*//' assets/stories/cocktail.txt | grep -v '^[[:space:]]*$' | head -1)
strip() {  # strip NAME AVATAR PACK "SAY"
  LIBGL_ALWAYS_SOFTWARE=${LIBGL_ALWAYS_SOFTWARE:-1} "$player" --pack "$3" --say "$4" --display headless \
    --size 240x240 --fps 25 --avatar "$2" --strip "$out/$1.png" --strip-frames 8 >/dev/null 2>&1
  echo "$out/$1.png"
}
strip valid_white_f_story assets/avatars/VALID_White_F_1_Casual.glb "$work/sample.scpk" "$story1"
strip valid_black_m_story assets/avatars/VALID_Black_M_1_Busi.glb "$work/sample.scpk" "$story1"
strip signer_story assets/avatar/signer.glb "$work/sample.scpk" "$story1"
strip godette_story tests/data/gltf/Godette_vrm_v4.vrm "$work/sample.scpk" "$story1"
strip robot_story tests/data/gltf/RobotExpressive.glb "$work/sample.scpk" "$story1"
strip valid_white_f_spell assets/avatars/VALID_White_F_1_Casual.glb "$work/lexicon.scpk" "#BONJOUR"
