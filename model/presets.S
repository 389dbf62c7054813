/* The shipped parameter sets and the paper's tables, linked into the binary so that build/armsim runs from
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
        .global arm_table1_json
arm_table1_json:
        .incbin "data/params/table1.json"
        .byte 0
        .global arm_paper_tables_csv
arm_paper_tables_csv:
        .incbin "data/paper_tables.csv"
        .byte 0
        .section .note.GNU-stack,"",@progbits
