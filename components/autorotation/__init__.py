"""autorotation: axial autorotative descent of a sounding-rocket first stage.

Model: Marques, "Rocket system recovery using rotative wings" (MSc extended abstract, IST Lisbon),
Blade Element Theory (BET) plus momentum-theory inflow.  SI units everywhere inside; degrees only
at the user interface.
"""

__version__ = "0.1.0"
