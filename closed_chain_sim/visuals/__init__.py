"""Seeing the robots: URDF writer and generation (``urdf``, ``generate``), drawing geometry shared by
both robots (``geometry``), animations from a bag's markers (``animation``, reads bags through
``closed_chain_sim.runtime``). ``urdf``, ``geometry`` and ``generate`` are numpy only (tested)."""
