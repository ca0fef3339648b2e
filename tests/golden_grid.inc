/* Golden answers of tests/test_profile_golden.c: label, lap time (exact, as a hex float), hash of the lap's
 * channels (FNV-1a 64); printed by the test itself. Produced by main at 890adb7, before the speed work. */
    {"moto centre L0", 0x1.3365911ba7498p+5, 0x47697a6ed5c90376ull}, /* 38.424593177836 s */
    {"moto centre L0 gradient+local", 0x1.93754d71376f2p+9, 0x9576eb60912eb303ull}, /* 806.916425849979 s */
    {"moto centre L1", 0x1.33722731547c6p+5, 0xf9154bc3fee36a8cull}, /* 38.430738816634 s */
    {"moto centre L2", 0x1.33722730c4367p+5, 0x8bd5f53d47ed0493ull}, /* 38.430738812435 s */
    {"moto centre L0+cap", 0x1.3367a24dd3d9dp+5, 0x512e522a8802ca8bull}, /* 38.425602539089 s */
    {"moto weave L0", 0x1.410ee2a880973p+5, 0xdf4f112c5b10a6d3ull}, /* 40.132268253731 s */
    {"moto weave L0 gradient+local", 0x1.a5638948925d2p+9, 0x6c6e3071de812777ull}, /* 842.777627059428 s */
    {"moto weave L1", 0x1.503f4f6e3f058p+5, 0x152d0cf6f6edb248ull}, /* 42.030913220690 s */
    {"moto weave L2", 0x1.50441bf36edefp+5, 0x88d9f0ba8de92d91ull}, /* 42.033256437131 s */
    {"moto weave L0+cap", 0x1.4df1490703f06p+5, 0x55f658cc1d313f69ull}, /* 41.742815069969 s */
    {"moto weave+cog L0", 0x1.410bde8299434p+5, 0x3a012b0bf96d4ddaull}, /* 40.130795498182 s */
    {"moto weave+cog L1", 0x1.5039832d312d3p+5, 0xe8ce1ab9a8aa6f51ull}, /* 42.028082230628 s */
    {"moto weave+cog L2", 0x1.503e4f9576f34p+5, 0xbc3bd60d92eecc27ull}, /* 42.030425231640 s */
    {"moto weave+cog L0+cap", 0x1.4ded977d4cf07p+5, 0x74fb7e54749d4415ull}, /* 41.741011599455 s */
    {"ggv centre L0", 0x1.42db767fb97a3p+5, 0x188f4812706aa5c3ull}, /* 40.357159612511 s */
    {"ggv centre L0 gradient+local", 0x1.a7c017786d474p+9, 0x349fda180d1cbf4full}, /* 847.500716260298 s */
    {"ggv centre L1", 0x1.42df7b43cdfc2p+5, 0x67faedbbe8478a97ull}, /* 40.359121827816 s */
    {"ggv centre L2", 0x1.42df7b43cdfc2p+5, 0x22e64f2be2b4c302ull}, /* 40.359121827816 s */
    {"ggv centre L0+cap", 0x1.42db767fb97a3p+5, 0x1f2ba11b8ed0ab81ull}, /* 40.357159612511 s */
    {"ggv weave L0", 0x1.4c79d2e7b24c3p+5, 0xab8ac64e963ead25ull}, /* 41.559484300736 s */
    {"ggv weave L0 gradient+local", 0x1.b45fe313ecbbbp+9, 0x1450a4527a595adcull}, /* 872.749117365448 s */
    {"ggv weave L1", 0x1.53f4c4df32bb5p+5, 0xbd97ead1155fbd47ull}, /* 42.494516128288 s */
    {"ggv weave L2", 0x1.53f84112268afp+5, 0xf8bd6ab3300fb085ull}, /* 42.496217862893 s */
    {"ggv weave L0+cap", 0x1.52e803eb6abdp+5, 0x9df8d717c0afc4d7ull}, /* 42.363288726039 s */
    {"ggv weave+cog L0", 0x1.4c7759571d154p+5, 0x54763f126c32059full}, /* 41.558275871825 s */
    {"ggv weave+cog L1", 0x1.53f182a1744bp+5, 0xd64b13a05b7b0785ull}, /* 42.492924939500 s */
    {"ggv weave+cog L2", 0x1.53f4fe840a4c4p+5, 0xa7f51c8f88b65aefull}, /* 42.494626075329 s */
    {"ggv weave+cog L0+cap", 0x1.52e4ca6c972e1p+5, 0x057b73a8127aa90full}, /* 42.361714218486 s */
