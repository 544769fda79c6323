#!/bin/bash
# extra scenes (creases, holes, mesh targets, paper scenes) — usage: outputs2.sh BINARY SRCDIR OUTDIR
B=$1; S=$2; O=$3
rm -rf $O; mkdir -p $O
cd $S
$B fit scenes/fig6_heuristics.json --out $O/fit_fig6 -q
$B form scenes/fig6_heuristics.json --out $O/form_fig6 -q
$B form scenes/teaser.json --out $O/form_teaser -q
$B fit scenes/stairs_top.json --out $O/fit_stairs_top -q
$B blocks scenes/stairs_bottom.json --out $O/blocks_stairs_bottom -q --formats glb,obj
$B blocks scenes/tristar.json --out $O/blocks_tristar -q --formats glb
$B fit tests/data/scenes/bumps_mesh.json --out $O/fit_bumps_mesh -q
$B blocks scenes/jeronimos.json --out $O/blocks_jeronimos -q --formats glb
echo done > $O/DONE
