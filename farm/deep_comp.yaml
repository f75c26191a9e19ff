# A deep comp of a whole shot as an Open Job Description job (the job model of AWS Deadline
# Cloud): one step whose tasks are contiguous chunks of frames, each task one `deepcut` shot
# command over its chunk. Checked and run by python/tests/test_farm.py (`openjd check`,
# `openjd run`); see docs/cli.md, "Render farms".
#
#   openjd check farm/deep_comp.yaml
#   openjd run farm/deep_comp.yaml --step Comp \
#     -p 'Inputs=/shots/sh010/beauty.#.exr /shots/sh010/fx.#.exr' \
#     -p Output=/shots/sh010/comp.#.exr -p Flat=/shots/sh010/comp-flat.#.exr \
#     -p Frames=1001-1240 -p ChunkSize=10 -p Threads=8
#
# Patterns are deepcut's (`#` four digits, `@` one, `%04d`); Inputs holds one or more,
# separated by spaces. A task's exit status is deepcut's: 0 when every frame of its chunk was
# written or skipped, else non-zero, and the engine retries it. With --skip-existing a retried
# task does only the frames still missing, and a killed task leaves no partial frame.
specificationVersion: 'jobtemplate-2023-09'
extensions:
- TASK_CHUNKING
name: 'deepcut {{Param.Operation}} {{Param.Frames}}'
parameterDefinitions:
- name: Deepcut
  type: STRING
  description: The deepcut command (a path, or a name found on PATH).
  default: deepcut
- name: Operation
  type: STRING
  description: The deepcut command to run on every frame.
  allowedValues: [merge, flatten, tidy, compress]
  default: merge
- name: Inputs
  type: STRING
  description: The input frame patterns, separated by spaces (beauty.#.exr fx.#.exr).
  minLength: 1
- name: Output
  type: STRING
  description: The output frame pattern (comp.#.exr); for flatten, the flat output.
  minLength: 1
- name: Flat
  type: STRING
  description: For merge, also the flattened result under this pattern; empty for none.
  default: ''
- name: Frames
  type: STRING
  description: The shot's frames, as Open Job Description ranges (1001-1240).
  default: 1-12
- name: ChunkSize
  type: INT
  description: Frames per task.
  minValue: 1
  default: 4
- name: Threads
  type: INT
  description: Threads per task (0 every core); give it the cores a task is given.
  minValue: 0
  default: 0
- name: Extra
  type: STRING
  description: More deepcut options for every task (--compression rle, --tolerance 0.01).
  default: ''
steps:
- name: Comp
  parameterSpace:
    taskParameterDefinitions:
    - name: Frame
      type: CHUNK[INT]
      range: '{{Param.Frames}}'
      chunks:
        defaultTaskCount: '{{Param.ChunkSize}}'
        rangeConstraint: CONTIGUOUS
  script:
    actions:
      onRun:
        command: bash
        args: ['{{Task.File.Run}}']
    embeddedFiles:
    - name: Run
      type: TEXT
      data: |
        set -euo pipefail
        # A chunk is one range, first-last (CONTIGUOUS), which --frames reads as it is.
        read -r -a inputs <<< '{{Param.Inputs}}'
        read -r -a extra <<< '{{Param.Extra}}'
        flat=()
        if [ -n '{{Param.Flat}}' ]; then flat=(--flat '{{Param.Flat}}'); fi
        set -x
        exec '{{Param.Deepcut}}' '{{Param.Operation}}' "${inputs[@]}" -o '{{Param.Output}}' \
          "${flat[@]}" "${extra[@]}" --frames '{{Task.Param.Frame}}' --skip-existing \
          --threads '{{Param.Threads}}'
