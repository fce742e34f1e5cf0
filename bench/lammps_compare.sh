#!/bin/sh
# Speed side by side with LAMMPS (29 Sep 2021) on one packing (4913 grains, ~3 MPa, static walls, no damping,
# dt = 2e-8 s, same skin and steps): crushprobe on 1 and 2 threads; LAMMPS `granular` hertz/material +
# mindlin/force and `gran/hertz/history` (Kn = 4/3 E*, Kt = 8 G*), each with 3 static `fix wall/gran` planes
# (6 walls), on 1 and 2 MPI ranks. Each repetition runs every configuration once, crushprobe and LAMMPS
# within the same minute or two (this VM's speed changes in phases of minutes: a ratio is only meaningful
# between runs of one phase); prints every run with its repetition, the median and best particle-steps/s per
# configuration, and the ratios: per repetition (paired, the same phase), their median, and each
# repetition's own 1-thread rate (which phase it ran in).
# Usage: bench/lammps_compare.sh <build dir> [steps] [reps]
set -eu
build=${1:?build dir}; steps=${2:-5000}; reps=${3:-3}; skin=1e-5
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
# Each rep: 1 and 2 threads with the default pair kernel, then 1 thread with the AVX-512 and the baseline
# (x86-64-v2) kernels, for the gain of vectorisation (skipped where the CPU lacks them).
tl="1 2 1:avx512 1:baseline"
"$build/tests/crushprobe_lammps_compare" "$work/packing.data" "$steps" "$skin" pack  # the packing, once
G=3e9; nu=0.3; mu=0.35
E=$(awk -v G=$G -v nu=$nu 'BEGIN{printf "%.17g", 2*G*(1+nu)}')
kn=$(awk -v G=$G -v nu=$nu 'BEGIN{printf "%.17g", 4/3*G/(1-nu)}')      # 4/3 E*, E* = G/(1-nu)
kt=$(awk -v G=$G -v nu=$nu 'BEGIN{printf "%.17g", 8*G/(2*(2-nu))}')    # 8 G*,  G* = G/(2(2-nu))
knw=$(awk -v G=$G -v nu=$nu 'BEGIN{printf "%.17g", 4/3*2*G*(1+nu)/(1-nu*nu)}')  # rigid wall
ktw=$(awk -v G=$G -v nu=$nu 'BEGIN{printf "%.17g", 8*G/(2-nu)}')
for style in granular history; do
  if [ $style = granular ]; then
    pair="pair_style granular
pair_coeff * * hertz/material $E 0.0 $nu damping viscoelastic tangential mindlin/force NULL 0.0 $mu rolling none twisting none"
  else
    pair="pair_style gran/hertz/history $kn $kt 0.0 0.0 $mu 1
pair_coeff * *"
  fi
  cat > "$work/in.$style" <<EOI
units si
atom_style sphere
atom_modify map array
boundary f f f
comm_modify vel yes
read_data $work/packing.data
$pair
neighbor $skin bin
neigh_modify delay 0 every 1 check yes
timestep 2e-8
fix 1 all nve/sphere
fix wx all wall/gran granular hertz $knw 0.0 tangential mindlin $ktw 0.0 0.0 xplane \$(xlo) \$(xhi)
fix wy all wall/gran granular hertz $knw 0.0 tangential mindlin $ktw 0.0 0.0 yplane \$(ylo) \$(yhi)
fix wz all wall/gran granular hertz $knw 0.0 tangential mindlin $ktw 0.0 0.0 zplane \$(zlo) \$(zhi)
thermo 1000
run $steps
EOI
done
rtt="$build/bench/line_round_trip"  # the phase of each repetition: the cache-line round trip between the 2 CPUs
for rep in $(seq "$reps"); do
  if [ -x "$rtt" ]; then "$rtt" 0 1 | awk -v r=$rep '{print r, "line_rtt", 0, $3}' >> "$work/rep.txt"; fi
  "$build/tests/crushprobe_lammps_compare" "$work/packing.data" "$steps" "$skin" $tl | awk -v r=$rep '{print; print r, $0 >> "'"$work/rep.txt"'"}' | tee -a "$work/cp.txt"
  for style in granular history; do for np in 1 2; do
    OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 mpirun --oversubscribe -np $np \
      lmp -in "$work/in.$style" -log "$work/log.$style.$np" -screen none -nocite
    awk -v s=$style -v np=$np '/^Loop time of/{printf "lammps_%s %d %.4g\n", s, np, $(NF-1)*$(NF-4)/$4}' \
      "$work/log.$style.$np" | tee -a "$work/cp.txt" | sed "s/^/$rep /" >> "$work/rep.txt"
    if [ "$rep" = 1 ]; then grep -h "^Neighbor list builds" "$work/log.$style.$np" | sed "s/^/lammps $style $np ranks: /" >&2; fi
  done; done
done
sort -k1,1 -k2,2n -k3,3g "$work/cp.txt" | awk '$1 ~ /^crushprobe/ || $1 ~ /^lammps_/ {k=$1" "$2; v[k]=v[k]" "$3; n[k]++}
  END{for (k in v){m=split(substr(v[k],2),a," "); med=a[int((m+1)/2)]; best=a[m]; printf "%s median %.4g best %.4g (%d runs)\n", k, med, best, m}}' \
  | sort > "$work/stats.txt"
cat "$work/stats.txt"
awk '{split($1" "$2,a," "); med[$1" "$2]=$4; best[$1" "$2]=$6}
  END{for (k in med){split(k,a," "); if (a[1] ~ /^crushprobe/) continue;
    printf "crushprobe(%d threads) / %s(%d ranks) = %.2f (medians), %.2f (bests)\n", a[2], a[1], a[2], med["crushprobe "a[2]]/med[k], best["crushprobe "a[2]]/best[k]}
    printf "crushprobe 2 threads / 1 thread = %.2f (medians), %.2f (bests)\n", med["crushprobe 2"]/med["crushprobe 1"], best["crushprobe 2"]/best["crushprobe 1"]
    for (k in med) if (k ~ /^crushprobe_/) printf "crushprobe(1 thread) / %s = %.2f (medians), %.2f (bests)\n", k, med["crushprobe 1"]/med[k], best["crushprobe 1"]/best[k]}' \
  "$work/stats.txt" | sort
# Paired: within each repetition (one phase of the machine), then the median over the repetitions.
echo "per repetition (paired ratios, same minute): rep, crushprobe 1-thread rate, 2t/1t, 1t/granular 1r, 1t/history 1r, 2t/granular 2r, 2t/history 2r, line round trip [ns] before the repetition"
awk '{r[$1]=1; v[$1" "$2" "$3]=$4}
  END{n=0; for (k in r) n++
    for (i=1; i<=n; i++) {
      c1=v[i" crushprobe 1"]; c2=v[i" crushprobe 2"]
      printf "%d %.4g %.3f %.3f %.3f %.3f %.3f %s\n", i, c1, c2/c1, c1/v[i" lammps_granular 1"], c1/v[i" lammps_history 1"],
        c2/v[i" lammps_granular 2"], c2/v[i" lammps_history 2"], (i" line_rtt 0" in v) ? v[i" line_rtt 0"] : "-"
    }}' "$work/rep.txt" | tee "$work/paired.txt"
for col in 3 4 5 6 7; do
  awk -v c=$col '{print $c}' "$work/paired.txt" | sort -g | awk -v c=$col '{a[NR]=$1}
    END{name[3]="2 threads / 1 thread"; name[4]="1 thread / LAMMPS granular 1 rank"; name[5]="1 thread / LAMMPS hertz/history 1 rank"
        name[6]="2 threads / LAMMPS granular 2 ranks"; name[7]="2 threads / LAMMPS hertz/history 2 ranks"
        printf "paired median: crushprobe %s = %.2f (range %.2f-%.2f, %d repetitions)\n", name[c], (NR%2)?a[(NR+1)/2]:0.5*(a[NR/2]+a[NR/2+1]), a[1], a[NR], NR}'
done
