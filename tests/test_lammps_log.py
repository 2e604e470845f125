"""What erosim reads from LAMMPS logs besides the thermo tables: ranks and memory."""

from erosim.analysis.lammps_output import erodents_at_rest, memory_mb, mpi_ranks

# the lines as LAMMPS 2025 prints them (a two-rank run with two run commands)
LOG = """LAMMPS (22 Jul 2025 - Update 4)
  1 by 2 by 1 MPI processor grid
Per MPI rank memory allocation (min/avg/max) = 139.1 | 185.8 | 232.5 Mbytes
   Step          Time
         0   0
Per MPI rank memory allocation (min/avg/max) = 140 | 190.5 | 241 Mbytes
   Step          Time
       100   1e-9
"""


def test_memory_is_the_largest_average_per_rank_times_the_ranks(tmp_path):
    log = tmp_path / "log.lammps"
    log.write_text(LOG)
    assert mpi_ranks(log) == 2
    assert memory_mb(log) == 2 * 190.5


def test_a_log_without_the_memory_line_has_no_memory(tmp_path):
    log = tmp_path / "log.lammps"
    log.write_text(LOG.replace("Per MPI rank memory", "Per rank"))
    assert memory_mb(log) is None
    log.write_text("LAMMPS (22 Jul 2025)\nERROR: Unknown command\n")
    assert mpi_ranks(log) is None and memory_mb(log) is None


def test_an_erodent_at_rest_is_read_from_the_fix_erodent_line(tmp_path):
    """fix erodent's at_rest line as the plugin prints it: erodent id -> (step, time)."""
    log = tmp_path / "log.lammps"
    log.write_text(LOG + "fix erodent: erodent 3 at rest at step 4120 (t = 3.30712e-05 s): in contact (16 contacts) "
                   "with kinetic energy below 0.01 of its launch's (0.285 J) for 1.56e-05 s; counted as done\n")
    assert erodents_at_rest(log) == {3: (4120, 3.30712e-05)}
    log.write_text(LOG)
    assert erodents_at_rest(log) == {}
    assert erodents_at_rest(tmp_path / "gone.lammps") == {}
