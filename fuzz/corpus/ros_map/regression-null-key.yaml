image: map.pgm
mode: scalQQQe
resolution: 0.1
!aeorigin: [0, a ,.p >0, 0]