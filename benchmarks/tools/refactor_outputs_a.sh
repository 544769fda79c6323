#!/bin/bash
# usage: outputs.sh BINARY SRCDIR OUTDIR
B=$1; S=$2; O=$3
rm -rf $O; mkdir -p $O
cd $S
$B fit scenes/paraboloid.json --out $O/fit_paraboloid -q
$B fit scenes/dome.json --out $O/fit_dome -q
$B form scenes/default.json --out $O/form_default -q
$B blocks scenes/dome.json --out $O/blocks_dome -q
$B blocks scenes/default.json --out $O/blocks_default -q --formats glb,obj,stl,3mf
$B simulate scenes/arch.json --out $O/sim_arch -q --protocol point-load --record
$B simulate scenes/incline.json --out $O/sim_incline -q
$B verify scenes/arch.json --out $O/verify_arch -q --load point
$B run scenes/arch.json --out $O/run_arch -q
$B run scenes/teaser.json --out $O/run_teaser -q
echo done > $O/DONE
