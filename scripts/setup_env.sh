#!/usr/bin/env bash
# Create .venv (Python 3.11), install the pinned dependencies and the project's packages, build a1_msgs.
# Idempotent: a second run only redoes what changed.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
PY=${PYTHON:-python3.11}
venv="$root/.venv"

if [ ! -x "$venv/bin/python" ]; then
  echo "[setup] creating $venv with $($PY --version)"
  "$PY" -m venv "$venv"
fi
# shellcheck disable=SC1091
. "$venv/bin/activate"

stamp="$venv/.requirements.sha"
want=$(sha256sum requirements.txt | cut -d' ' -f1)
if [ "$(cat "$stamp" 2>/dev/null)" != "$want" ]; then
  echo "[setup] installing pinned dependencies (first run downloads torch: a few GB)"
  pip install --quiet --upgrade pip
  pip install --quiet -r requirements.txt
  echo "$want" > "$stamp"
fi

# The ROS wheels bake their build machine's Python paths into their CMake exports.
py_inc=$(python -c "import sysconfig; print(sysconfig.get_paths()['include'])")
np_inc=$(python -c "import numpy; print(numpy.get_include())")
{ grep -rl "/opt/python/cp311-cp311" "$venv/share" --include='*.cmake' 2>/dev/null || true; } | while read -r f; do
  sed -i -e "s#/opt/python/cp311-cp311/lib/python3.11/site-packages/numpy/_core/include#$np_inc#g" \
         -e "s#/opt/python/cp311-cp311/include/python3.11#$py_inc#g" "$f"
done

# The project's own Python packages, editable, so the venv runs the working tree.
packages=(a1_core a1_ros a1_sim a1_bag a1_bag_transport a1_policy a1_saliency a1_bringup)
scripts=(a1-stack a1-record a1-play a1-saliency a1-train a1-bench sim_node policy_node recorder_node player_node)
editable() {
  local args=()
  for package in "${packages[@]}"; do args+=(-e "ros_ws/src/$package"); done
  pip install --quiet --no-deps --no-build-isolation "${args[@]}" -e . 2>&1 \
    | grep -v -E "BuildBackendWarning|!!|\*\*\*|Please be careful|name as your package|with strategy|^ *$" || true
}
if ! python -c "import $(IFS=,; echo "${packages[*]}"), training" 2>/dev/null \
   || [ "$(cat "$venv/.editable.sha" 2>/dev/null)" != "$(cat ros_ws/src/*/setup.py pyproject.toml | sha256sum)" ]; then
  echo "[setup] installing the project's packages (editable)"
  editable
  missing() { for exe in "${scripts[@]}"; do [ -x "$venv/bin/$exe" ] || echo "$exe"; done; }
  if [ -n "$(missing)" ]; then  # a command that moved between packages can be removed by the old one's uninstall
    echo "[setup] $(missing | tr '\n' ' ')went missing in the reinstall (moved between packages): installing again"
    editable
  fi
  if [ -n "$(missing)" ]; then
    echo "[setup] error: $(missing | tr '\n' ' ')still missing after installing the packages; see pip's output above" >&2
    exit 1
  fi
  cat ros_ws/src/*/setup.py pyproject.toml | sha256sum > "$venv/.editable.sha"
fi

# Build the interfaces. RPATH points the generated Python extensions at their libraries.
export AMENT_PREFIX_PATH="$venv${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}"
msgs_stamp="ros_ws/install/.a1_msgs.sha"
msgs_want=$(cat ros_ws/src/a1_msgs/CMakeLists.txt ros_ws/src/a1_msgs/package.xml ros_ws/src/a1_msgs/msg/*.msg | sha256sum | cut -d' ' -f1)
if [ "$(cat "$msgs_stamp" 2>/dev/null)" != "$msgs_want" ]; then
  echo "[setup] building a1_msgs with colcon"
  (cd ros_ws && colcon --log-base log build --merge-install --packages-select a1_msgs \
     --event-handlers console_direct- \
     --cmake-args -DBUILD_TESTING=OFF -DPython3_EXECUTABLE="$venv/bin/python" \
       "-DCMAKE_INSTALL_RPATH=$root/ros_ws/install/lib" >/dev/null)
  echo "$msgs_want" > "$msgs_stamp"
fi

# Interfaces the PyPI wheels lack (scripts/ros_fallback/README.md), built only where they are missing.
fallback_stamp="ros_ws/install/.ros_fallback.sha"
fallback_want=$(cat scripts/ros_fallback/*/CMakeLists.txt scripts/ros_fallback/*/package.xml scripts/ros_fallback/*/msg/*.msg | sha256sum | cut -d' ' -f1)
if ! python -c "import tf2_msgs.msg" 2>/dev/null || [ "$(cat "$fallback_stamp" 2>/dev/null)" != "$fallback_want" ]; then
  if [ -f "$fallback_stamp" ] || ! python -c "import tf2_msgs.msg" 2>/dev/null; then
    echo "[setup] building the fallback interfaces (tf2_msgs) with colcon"
    (cd ros_ws && colcon --log-base log build --merge-install --base-paths ../scripts/ros_fallback \
       --build-base build_fallback --event-handlers console_direct- \
       --cmake-args -DBUILD_TESTING=OFF -DPython3_EXECUTABLE="$venv/bin/python" \
         "-DCMAKE_INSTALL_RPATH=$root/ros_ws/install/lib" >/dev/null)
    echo "$fallback_want" > "$fallback_stamp"
  fi
fi

# Make the workspace visible to the venv's Python without sourcing setup.bash: the ROS wheels'
# bootstrapper re-executes Python with LD_LIBRARY_PATH, so set ours before it runs (a1_ sorts first).
site=$(python -c "import sysconfig; print(sysconfig.get_paths()['purelib'])")
cat > "$site/a1_ros_ws.pth" <<PTH
$root/ros_ws/install/lib/python3.11/site-packages
import os; os.environ["LD_LIBRARY_PATH"] = "$root/ros_ws/install/lib" + ((":" + os.environ["LD_LIBRARY_PATH"]) if os.environ.get("LD_LIBRARY_PATH") else ""); os.environ.setdefault("AMENT_PREFIX_PATH", "$root/ros_ws/install:$venv")
PTH
python -c "import a1_msgs.msg, tf2_msgs.msg, rclpy" && echo "[setup] ready: . .venv/bin/activate"
