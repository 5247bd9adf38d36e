"""Tests of the balance controller core (octopod_ros.core.control)."""
