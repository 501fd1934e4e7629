"""An SSP run under libcosim (libcosimpy), sampled: shared by the
third-party checks."""
import tempfile
import zipfile

from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimObserver import CosimObserver


def sample_ssp(ssp, times, signals):
    """Runs `ssp` under libcosim at a 1 ms step and yields, at each time of
    `times` [s], (t, [value of each "instance.variable" of `signals`]).
    Raises RuntimeError naming the time if a step fails."""
    with tempfile.TemporaryDirectory() as d:
        with zipfile.ZipFile(ssp) as z:
            z.extractall(d)
        execution = CosimExecution.from_ssp_file(d, step_size=1_000_000)
        observer = CosimObserver.create_last_value()
        execution.add_observer(observer=observer)
        index = {i.name.decode(): i.index for i in execution.slave_infos()}
        refs = {n: {v.name.decode(): v.reference for v in execution.slave_variables(slave_index=i)}
                for n, i in index.items()}
        wanted = [s.split(".", 1) for s in signals]
        for t in times:
            if not execution.simulate_until(target_time=int(round(t * 1e9))):
                raise RuntimeError(f"libcosim simulate_until {t} s failed")
            yield t, [observer.last_real_values(slave_index=index[inst],
                                                variable_references=[refs[inst][var]])[0]
                      for inst, var in wanted]
