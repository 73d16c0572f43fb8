"""Column index of each MF coefficient in the kernel parameter matrix.

Generated from :data:`NAMES` (the order of the columns of
:meth:`sim.tire.parameters.MFParameterBatch.matrix`); the compiled kernel
reads ``p[ix.PKY1]``. A test checks that the constants match ``NAMES``.
"""

NAMES: tuple[str, ...] = (
    "VXLOW",
    "LONGVL",
    "FNOMIN",
    "LFZO",
    "NOMPRES",
    "UNLOADED_RADIUS",
    "ALPMIN",
    "ALPMAX",
    "CAMMIN",
    "CAMMAX",
    "FZMIN",
    "FZMAX",
    "PRESMIN",
    "PRESMAX",
    "KPUMIN",
    "KPUMAX",
    "LCX",
    "LMUX",
    "LEX",
    "LKX",
    "LHX",
    "LVX",
    "LCY",
    "LMUY",
    "LEY",
    "LKY",
    "LKYC",
    "LKZC",
    "LHY",
    "LVY",
    "LTR",
    "LRES",
    "LXAL",
    "LYKA",
    "LVYKA",
    "LS",
    "LMX",
    "LVMX",
    "LMY",
    "PCX1",
    "PDX1",
    "PDX2",
    "PDX3",
    "PEX1",
    "PEX2",
    "PEX3",
    "PEX4",
    "PKX1",
    "PKX2",
    "PKX3",
    "PHX1",
    "PHX2",
    "PVX1",
    "PVX2",
    "PPX1",
    "PPX2",
    "PPX3",
    "PPX4",
    "RBX1",
    "RBX2",
    "RBX3",
    "RCX1",
    "REX1",
    "REX2",
    "RHX1",
    "QSX1",
    "QSX2",
    "QSX3",
    "QSX4",
    "QSX5",
    "QSX6",
    "QSX7",
    "QSX8",
    "QSX9",
    "QSX10",
    "QSX11",
    "QSX12",
    "QSX13",
    "QSX14",
    "PPMX1",
    "PCY1",
    "PDY1",
    "PDY2",
    "PDY3",
    "PEY1",
    "PEY2",
    "PEY3",
    "PEY4",
    "PEY5",
    "PKY1",
    "PKY2",
    "PKY3",
    "PKY4",
    "PKY5",
    "PKY6",
    "PKY7",
    "PHY1",
    "PHY2",
    "PHY3",
    "PVY1",
    "PVY2",
    "PVY3",
    "PVY4",
    "PPY1",
    "PPY2",
    "PPY3",
    "PPY4",
    "PPY5",
    "RBY1",
    "RBY2",
    "RBY3",
    "RBY4",
    "RCY1",
    "REY1",
    "REY2",
    "RHY1",
    "RHY2",
    "RVY1",
    "RVY2",
    "RVY3",
    "RVY4",
    "RVY5",
    "RVY6",
    "QSY1",
    "QSY2",
    "QSY3",
    "QSY4",
    "QSY5",
    "QSY6",
    "QSY7",
    "QSY8",
    "QBZ1",
    "QBZ2",
    "QBZ3",
    "QBZ4",
    "QBZ5",
    "QBZ9",
    "QBZ10",
    "QCZ1",
    "QDZ1",
    "QDZ2",
    "QDZ3",
    "QDZ4",
    "QDZ6",
    "QDZ7",
    "QDZ8",
    "QDZ9",
    "QDZ10",
    "QDZ11",
    "QEZ1",
    "QEZ2",
    "QEZ3",
    "QEZ4",
    "QEZ5",
    "QHZ1",
    "QHZ2",
    "QHZ3",
    "QHZ4",
    "PPZ1",
    "PPZ2",
    "SSZ1",
    "SSZ2",
    "SSZ3",
    "SSZ4",
)

VXLOW = 0
LONGVL = 1
FNOMIN = 2
LFZO = 3
NOMPRES = 4
UNLOADED_RADIUS = 5
ALPMIN = 6
ALPMAX = 7
CAMMIN = 8
CAMMAX = 9
FZMIN = 10
FZMAX = 11
PRESMIN = 12
PRESMAX = 13
KPUMIN = 14
KPUMAX = 15
LCX = 16
LMUX = 17
LEX = 18
LKX = 19
LHX = 20
LVX = 21
LCY = 22
LMUY = 23
LEY = 24
LKY = 25
LKYC = 26
LKZC = 27
LHY = 28
LVY = 29
LTR = 30
LRES = 31
LXAL = 32
LYKA = 33
LVYKA = 34
LS = 35
LMX = 36
LVMX = 37
LMY = 38
PCX1 = 39
PDX1 = 40
PDX2 = 41
PDX3 = 42
PEX1 = 43
PEX2 = 44
PEX3 = 45
PEX4 = 46
PKX1 = 47
PKX2 = 48
PKX3 = 49
PHX1 = 50
PHX2 = 51
PVX1 = 52
PVX2 = 53
PPX1 = 54
PPX2 = 55
PPX3 = 56
PPX4 = 57
RBX1 = 58
RBX2 = 59
RBX3 = 60
RCX1 = 61
REX1 = 62
REX2 = 63
RHX1 = 64
QSX1 = 65
QSX2 = 66
QSX3 = 67
QSX4 = 68
QSX5 = 69
QSX6 = 70
QSX7 = 71
QSX8 = 72
QSX9 = 73
QSX10 = 74
QSX11 = 75
QSX12 = 76
QSX13 = 77
QSX14 = 78
PPMX1 = 79
PCY1 = 80
PDY1 = 81
PDY2 = 82
PDY3 = 83
PEY1 = 84
PEY2 = 85
PEY3 = 86
PEY4 = 87
PEY5 = 88
PKY1 = 89
PKY2 = 90
PKY3 = 91
PKY4 = 92
PKY5 = 93
PKY6 = 94
PKY7 = 95
PHY1 = 96
PHY2 = 97
PHY3 = 98
PVY1 = 99
PVY2 = 100
PVY3 = 101
PVY4 = 102
PPY1 = 103
PPY2 = 104
PPY3 = 105
PPY4 = 106
PPY5 = 107
RBY1 = 108
RBY2 = 109
RBY3 = 110
RBY4 = 111
RCY1 = 112
REY1 = 113
REY2 = 114
RHY1 = 115
RHY2 = 116
RVY1 = 117
RVY2 = 118
RVY3 = 119
RVY4 = 120
RVY5 = 121
RVY6 = 122
QSY1 = 123
QSY2 = 124
QSY3 = 125
QSY4 = 126
QSY5 = 127
QSY6 = 128
QSY7 = 129
QSY8 = 130
QBZ1 = 131
QBZ2 = 132
QBZ3 = 133
QBZ4 = 134
QBZ5 = 135
QBZ9 = 136
QBZ10 = 137
QCZ1 = 138
QDZ1 = 139
QDZ2 = 140
QDZ3 = 141
QDZ4 = 142
QDZ6 = 143
QDZ7 = 144
QDZ8 = 145
QDZ9 = 146
QDZ10 = 147
QDZ11 = 148
QEZ1 = 149
QEZ2 = 150
QEZ3 = 151
QEZ4 = 152
QEZ5 = 153
QHZ1 = 154
QHZ2 = 155
QHZ3 = 156
QHZ4 = 157
PPZ1 = 158
PPZ2 = 159
SSZ1 = 160
SSZ2 = 161
SSZ3 = 162
SSZ4 = 163
