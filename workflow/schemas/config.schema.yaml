$schema: "https://json-schema.org/draft/2020-12/schema"
description: configuration of the root-matted soil cutting pipeline
type: object
additionalProperties: false
required: [engines, scenes]
properties:
  engines:
    type: array
    items: {enum: [native, yade, liggghts]}
    minItems: 1
    uniqueItems: true
  scenes:
    description: the scenes every engine runs and compares (empty for a config of studies alone)
    type: array
    items: {type: string, pattern: "\\.ya?ml$"}
  expected: {type: string}
  studies:
    type: object
    additionalProperties: false
    properties:
      work_precision:
        oneOf:
          - type: "null"
          - type: object
            additionalProperties: false
            required: [fractions, scenes]
            properties:
              fractions:
                description: dt as fractions of each scene's stable bound, at least 6 over 1.5 decades
                type: array
                items: {type: number, exclusiveMinimum: 0, maximum: 1}
                minItems: 6
              replicas: {type: integer, minimum: 1}
              repeats: {type: integer, minimum: 1}
              target: {type: number, exclusiveMinimum: 0}
              scenes:
                type: array
                minItems: 1
                items:
                  type: object
                  additionalProperties: false
                  required: [file, measures]
                  properties:
                    file: {type: string, pattern: "\\.ya?ml$"}
                    measures: {type: array, minItems: 1, items: {enum: [vx, vy, omega, dx]}}
                    reference: {enum: [native]}
                    duration: {type: number, exclusiveMinimum: 0, description: "end the variant here (s)"}
              plateaus:
                type: object
                description: "scene.measure or measure -> why the error stops falling with dt and how large that is"
                additionalProperties:
                  type: object
                  additionalProperties: false
                  required: [cause, size]
                  properties:
                    cause: {type: string, description: "the model difference that dt does not remove"}
                    size: {type: number, exclusiveMinimum: 0, description: "its size, as a relative error (the measure's scale)"}
              cut:
                type: ["object", "null"]
                additionalProperties: false
                required: [scene, factors, reference_factor, packings]
                properties:
                  scene: {type: string, pattern: "\\.ya?ml$"}
                  factors: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 1}
                  reference_factor: {type: number, exclusiveMinimum: 0}
                  packings: {type: integer, minimum: 2}
                  jitter: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 0.5}
      findings:
        oneOf:
          - type: "null"
          - type: object
            additionalProperties: false
            required: [packings, comparisons]
            properties:
              packings: {type: integer, minimum: 2}
              jitter: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 0.5}
              scenes: {type: array, items: {type: string, pattern: "\\.ya?ml$"}}
              folder: {type: string, pattern: "^[A-Za-z0-9][A-Za-z0-9_\\-]*$",
                       description: "results/studies/FOLDER/ (default findings): two configs' findings side by side"}
              comparisons:
                type: array
                minItems: 1
                items:
                  type: object
                  additionalProperties: false
                  required: [finding, measure, a, expect]
                  properties:
                    finding: {type: string}
                    measure: {type: string}
                    measure_b: {type: string}
                    a: {type: string, pattern: "\\.ya?ml$"}
                    b: {type: string, pattern: "\\.ya?ml$"}
                    below: {type: number}
                    expect: {enum: [greater, less]}
      root_density:
        oneOf:
          - type: "null"
          - type: object
            additionalProperties: false
            required: [packings, grown]
            properties:
              packings: {type: integer, minimum: 2}
              jitter: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 0.5}
              straight: {type: array, items: {type: string, pattern: "\\.ya?ml$"}}
              grown: {type: array, minItems: 1, items: {type: string, pattern: "\\.ya?ml$"}}
      paper_figures: {type: boolean}
      sweeps:
        type: ["object", "null"]
        propertyNames: {pattern: "^[A-Za-z0-9][A-Za-z0-9-]*$"}
        additionalProperties:
          type: object
          additionalProperties: false
          required: [base, vary]
          properties:
            base: {type: string, pattern: "\\.ya?ml$"}
            vary:
              type: object
              minProperties: 1
              propertyNames: {type: string, description: "dotted scene keys (blade.depth), checked by workflow/lib/checks.py"}
              additionalProperties: {type: array, minItems: 1}
            packings: {type: integer, minimum: 1}
            jitter: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 0.5}
            measures: {type: array, items: {type: string, pattern: "^[a-z_0-9]+$"}, minItems: 1}
            reference:
              description: one value of each varied key; the summary then compares every variant with it
              type: object
      theory:
        type: ["object", "null"]
        propertyNames: {pattern: "^[A-Za-z0-9][A-Za-z0-9-]*$"}
        additionalProperties:
          type: object
          additionalProperties: false
          required: [sweeps]
          properties:
            sweeps: {type: array, items: {type: string}, minItems: 1}
            lab:
              type: object
              additionalProperties: false
              properties:
                samples: {type: integer, minimum: 1, maximum: 30}
                jitter: {type: number, minimum: 0, exclusiveMaximum: 0.5}
                size: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 2, maxItems: 2}
                rate: {type: number, exclusiveMinimum: 0}
                strain_max: {type: number, exclusiveMinimum: 0}
                pressures: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 2}
                material: {type: string}
                tests: {type: array, items: {enum: [biaxial, tension, interface]}, minItems: 1}
                rate_check: {type: number, minimum: 0, maximum: 1}
                seat_window: {type: integer, minimum: 1, maximum: 100}
      stability: {type: boolean}
      extreme_cases: {type: boolean}
      bench:
        oneOf:
          - type: boolean
          - type: object
            additionalProperties: false
            properties:
              full: {type: boolean}
              repeat_external: {type: integer, minimum: 1}
