#!/bin/bash
#PBS -N rhomboid_row2
#PBS -l select=2:ncpus=16:mpiprocs=16
#PBS -l walltime=12:00:00
#PBS -j oe
#PBS -q workq

# erosim job "rhomboid_row2": 32 MPI rank(s); written by `erosim submit`, run as is.
set -euo pipefail
cd /scratch/erosim/runs/rhomboid_row2

export OMP_NUM_THREADS=1

# submitted again (after its time limit), the job goes on from the run's newest checkpoint
[ -e summary.json ] && exit 0
SCRIPT=$(erosim run --resume . --script-only)
if [ "$SCRIPT" != finished ]; then
  LOG=log.lammps; [ "$SCRIPT" = in.lammps ] || LOG="log.${SCRIPT%.lammps}.lammps"
  START=$SECONDS
  mpiexec -n 32 lmp -in "$SCRIPT" -log "$LOG" -nocite >> lammps.out 2>&1
  # finished: the marker erosim reads, and nothing to continue from (a checkpoint holds the target)
  MARKER=lammps.finished.json; [ "$SCRIPT" = in.lammps ] || MARKER="lammps.${SCRIPT%.lammps}.finished.json"
  printf '{"script": "%s", "nprocs": 32, "wall_seconds": %d, "launcher": "job"}\n' "$SCRIPT" \
    $((SECONDS - START)) > "$MARKER"
  rm -f checkpoint.a.restart checkpoint.b.restart
fi

erosim analyze . || echo "erosim: analysis failed, outputs kept in $PWD" >&2

