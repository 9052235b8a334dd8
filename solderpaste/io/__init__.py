"""netCDF-4 archives of studies: one file, one group per study, atomic writes.

>>> from solderpaste import io
>>> io.save(ds, "results.nc")            # doctest: +SKIP
'viscosity-curves'
>>> io.open_study("results.nc", "viscosity-curves")   # doctest: +SKIP
>>> solderpaste.run(io.stored_scene("results.nc", "viscosity-curves"))  # doctest: +SKIP
"""

from solderpaste.io.archive import (
    ARCHIVE_VERSION,
    StudyInfo,
    list_studies,
    open_study,
    save,
    stored_scene,
)

__all__ = ["ARCHIVE_VERSION", "StudyInfo", "list_studies", "open_study", "save", "stored_scene"]
