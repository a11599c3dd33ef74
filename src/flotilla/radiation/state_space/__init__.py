"""State-space realisation of the radiation kernels: the memory force without convolution.

The memory term of the Cummins equation, ``mu(t) = int_0^Tc K(tau) nu(t - tau) dtau``
(:mod:`flotilla.radiation.convolution`), is replaced by ``z' = A_r z + B_r nu``, ``mu = C_r z``:
one small stable block per significant kernel entry, made passive as a whole, entries that
cannot be fitted left to the convolution. The theory, the conventions and the choices are in
docs/theory.md ("State-space radiation").

Modules, bottom up:

- :mod:`.realisation`: the system (:class:`RadiationStateSpace`) and its responses;
- :mod:`.poles`: ERA and vector-fitting poles of one entry;
- :mod:`.target`: the least-squares problem of one entry (residues, pole refinement);
- :mod:`.entry_fit`: the order search of one entry;
- :mod:`.passivity`: the passivity check and its enforcement by residue perturbation;
- :mod:`.matrix_fit`: the fit of one kernel matrix (entries, passivity, fallbacks);
- :mod:`.cache`: the disk cache, keyed by every input and every module the fit depends on;
- :mod:`.fit`: :func:`fit_radiation`, body by body for bodies without interaction.
"""

from .fit import fit_radiation
from .passivity import passivity_violation
from .realisation import RadiationStateSpace, derivative, frequency_response, impulse_response, output

__all__ = ["RadiationStateSpace", "fit_radiation", "frequency_response", "impulse_response",
           "derivative", "output", "passivity_violation"]
