"""Independent oracles for the octopod dynamics (test dependencies, never imported by the library).

* :mod:`.pinocchio_octopod`: tree model + RNEA with external constraint wrenches (Pinocchio 4.1);
  the minimum-norm joint wrenches over the tree's equilibrium set, same norm as the thesis.
"""
