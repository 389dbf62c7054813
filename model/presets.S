/* The shipped parameter sets, linked into the binary so that build/armsim runs from
 * anywhere. Paths are relative to the top of the tree, where make runs. */
        .section .rodata
        .global arm_preset_paper_json
arm_preset_paper_json:
        .incbin "data/params/paper.json"
        .byte 0
        .global arm_preset_consistent_json
arm_preset_consistent_json:
        .incbin "data/params/consistent.json"
        .byte 0
        .section .note.GNU-stack,"",@progbits
