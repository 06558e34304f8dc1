"""Controllers of the paper (Sec. 3-4) as CasADi expressions, generated into the C step.

``gains`` (gain and option vectors), ``laws`` (ABSM Eq. 20, SM Eq. 24, PD Eq. 25),
``impedance`` (the variable impedance outer loop, Eq. 27 and 45-47), ``profiles`` (Table 2
impedance profiles), ``step`` (observer Eq. 40 + impedance + law: one controller period).
"""
