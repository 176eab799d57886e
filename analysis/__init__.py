"""Analytic model of the spheroidal squirmer, observables, aggregation and figures."""
