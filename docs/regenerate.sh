#!/usr/bin/env bash
# Regenerates the README's figures (docs/*.png) from full-length runs of the
# shipped scenarios; about 6 minutes on 2 cores. The replay picture needs
# Chromium on PATH (Debian: apt-get install chromium). Run from an environment
# where drake-admittance is installed (e.g. .venv/bin on PATH).
set -euo pipefail
cd "$(dirname "$0")/.."
out=results/docs
da=${DRAKE_ADMITTANCE:-drake-admittance}
"$da" run baxter_nn_tracking --out "$out/baxter_nn_tracking" --overwrite
"$da" run baxter_admittance --out "$out/baxter_admittance" --overwrite
"$da" compare baxter_saturation --comparison baxter_saturation --out "$out/baxter_saturation" --overwrite
"$da" compare planar_saturation_comparison --comparison planar_saturation --out "$out/planar_saturation" --overwrite
"$da" compare planar_collision_comparison --comparison planar_collision_ablation --out "$out/planar_collision_ablation" --overwrite
"$da" compare baxter_wall_contact --comparison baxter_wall --out "$out/baxter_wall" --overwrite
"$da" compare baxter_wall_contact --comparison baxter_task_space --out "$out/baxter_task_space" --overwrite
for arm in iiwa14 panda; do
  "$da" run "$arm" --scenario-name "${arm}_nn_tracking" --out "$out/${arm}_nn_tracking" --overwrite
  "$da" run "$arm" --scenario-name "${arm}_admittance" --out "$out/${arm}_admittance" --overwrite
  "$da" compare "$arm" --comparison "${arm}_wall" --out "$out/${arm}_wall" --overwrite
done
"$da" compare arms_admittance --comparison arms_admittance --out "$out/arms_admittance" --overwrite
cp "$out/baxter_nn_tracking/ee_tracking.png" docs/fig06_baxter_ee_tracking.png
cp "$out/baxter_saturation/tracking_error.png" docs/fig08_baxter_saturation_tracking_error.png
cp "$out/baxter_saturation/control_input.png" docs/fig09_baxter_saturation_control_input.png
cp "$out/baxter_admittance/reference.png" docs/fig10_baxter_admittance_reference.png
cp "$out/baxter_admittance/observer.png" docs/fig12_baxter_admittance_observer.png
cp "$out/planar_saturation/control_input.png" docs/fig15_planar_saturation_control_input.png
cp "$out/planar_saturation/joint_tracking.png" docs/fig13_planar_saturation_tracking.png
cp "$out/planar_collision_ablation/contact_torque.png" docs/fig19_planar_collision_contact_torque.png
cp "$out/baxter_wall/contact_torque.png" docs/baxter_wall_contact_torque.png
cp "$out/baxter_task_space/contact_force.png" docs/baxter_task_space_contact_force.png
cp "$out/baxter_task_space/hand_path.png" docs/baxter_task_space_hand_path.png
cp "$out/iiwa14_wall/contact_force.png" docs/iiwa14_wall_contact_force.png
cp "$out/panda_wall/contact_force.png" docs/panda_wall_contact_force.png
cp "$out/arms_admittance/reference.png" docs/arms_admittance_reference.png
"${PYTHON:-python}" docs/make_animation_screenshot.py "$out/baxter_wall/baxter_wall_admittance"
echo "figures written to docs/"
